//! End-to-end checks of the explicit engine against closed forms: decks in, histories out.

mod common;
use common::*;

/// Steel: E 210 GPa, nu 0.3, rho 7800 -> dilatational wave speed
/// c_d = sqrt((lambda + 2 mu) / rho) = sqrt(282.69e9 / 7800) = 6020.2 m/s.
fn steel_cd() -> f64 {
    let (e, nu, rho) = (2.1e11_f64, 0.3_f64, 7800.0_f64);
    (e * (1.0 - nu) / ((1.0 + nu) * (1.0 - 2.0 * nu)) / rho).sqrt()
}

#[test]
fn plane_wave_in_a_laterally_constrained_bar() {
    // 1 x 1 x 100 elements of 10 mm; lateral displacements held everywhere, so the bar is in
    // uniaxial strain and the wave runs at c_d. The end z = 0 is pushed at v = 1 m/s.
    // One-dimensional wave theory: behind the front sigma_33 = -rho c_d v.
    let (dx, n, v) = (0.01, 100usize, 1.0);
    let deck = format!(
        "*Heading\nplane wave\n{}{}*Solid Section, elset=ALL, material=STEEL\n*Step, name=wave\n*Dynamic, Explicit\n, 1.2e-4\n*Boundary\nALL_NODES, 1, 2\n*Boundary, type=VELOCITY\nZ0, 3, 3, {v}\n*Output, history, time interval=2e-7\n*Element Output, elset=E50\nS33\n*End Step\n",
        hex_grid("C3D8R", [1, 1, n], [dx, dx, dx * n as f64]),
        STEEL
    )
    .replace("*Solid Section", "*Nset, nset=ALL_NODES, generate\n1, 404, 1\n*Elset, elset=E50\n50\n*Solid Section");
    let dir = out_dir("plane_wave");
    let out = run_deck(&deck, &dir, "wave", 1);
    assert!(out.aborted.is_none());
    let h = Table::read(&dir.join("history.csv"));
    let t = h.time();
    let s = h.column("S33:E50");
    let cd = steel_cd();
    let expected = -7800.0 * cd * v;
    // Element 50 has its centre at z = 0.495 m: the front arrives at 0.495 / c_d = 82.2 us.
    let arrival_exact = 0.495 / cd;
    let arrival = t[s
        .iter()
        .position(|&x| x < 0.5 * expected)
        .expect("the wave never arrived")];
    // Arrival within one element transit time dx / c_d (1.66 us), as the issue asks.
    assert!(
        (arrival - arrival_exact).abs() < dx / cd,
        "arrival {arrival:e} s vs {arrival_exact:e} s"
    );
    // Plateau: mean over the window from 10 element transits after the front to the end
    // (before the reflection from the free end returns at 2 x 1 m / c_d = 332 us).
    let window: Vec<f64> = t
        .iter()
        .zip(&s)
        .filter(|(&ti, _)| ti > arrival_exact + 10.0 * dx / cd)
        .map(|(_, &si)| si)
        .collect();
    let mean = window.iter().sum::<f64>() / window.len() as f64;
    // Within 2 % of rho c_d v (issue 2).
    assert!(
        ((mean - expected) / expected).abs() < 0.02,
        "plateau {mean:e} Pa vs rho c_d v = {expected:e} Pa"
    );
}

#[test]
fn spring_mass_oscillates_with_its_period_and_conserves_energy() {
    // m = 2 kg on k = 800 N/m: T = 2 pi sqrt(m/k) = 0.314159 s. Fixed increment 1e-4 s: the
    // central-difference period error (omega dt)^2 / 24 = 1.7e-7 is far below the 0.5 % asked.
    let deck = "*Heading\nspring-mass\n*Node\n1, 0, 0, 0\n2, 1, 0, 0\n*Element, type=SPRINGA, elset=SPRING\n1, 1, 2\n*Element, type=MASS, elset=M\n2, 2\n*Spring, elset=SPRING\n\n800.\n*Mass, elset=M\n2.\n*Nset, nset=TIP\n2\n*Boundary\n1, ENCASTRE\n2, 2, 3\n*Initial Conditions, type=VELOCITY\nTIP, 1, 1.0\n*Step, name=free\n*Dynamic, Explicit, direct user control\n1e-4, 1.0\n*Output, history, frequency=1\n*Node Output, nset=TIP\nU1\n*Energy Output\nALLKE, ALLSE, ETOTAL\n*End Step\n";
    let dir = out_dir("spring_mass");
    let out = run_deck(deck, &dir, "sm", 1);
    assert!(out.aborted.is_none());
    let h = Table::read(&dir.join("history.csv"));
    let z = zero_crossings(&h.time(), &h.column("U1:N2"));
    // Crossings at t = 0 (start), T/2, T, ... : the period from the first and the last.
    let z: Vec<f64> = z.into_iter().filter(|&t| t > 1e-3).collect();
    let period = 2.0 * (z[z.len() - 1] - z[0]) / (z.len() - 1) as f64;
    let exact = 2.0 * std::f64::consts::PI * (2.0_f64 / 800.0).sqrt();
    assert!(
        ((period - exact) / exact).abs() < 0.005,
        "period {period} s vs {exact} s"
    );
    // Undamped: energy balance within 0.5 % (issue 2).
    assert!(
        out.summary.max_energy_error < 0.005,
        "energy error {}",
        out.summary.max_energy_error
    );
    // The amplitude v0 sqrt(m/k) = 0.05 m.
    let umax = h.column("U1:N2").iter().cloned().fold(0.0, f64::max);
    assert!((umax - 0.05).abs() < 0.05 * 0.005);
}

/// Cantilever along x, 20 beam elements, clamped at x = 0, excited by an initial velocity
/// shaped like the first mode (v proportional to (x/L)^2); returns the measured first
/// natural frequency from the zero crossings of the tip displacement.
fn cantilever_frequency(etype: &str) -> f64 {
    let (l, n) = (1.0_f64, 20usize);
    let mut deck = String::from("*Heading\ncantilever\n*Node\n");
    for i in 0..=n {
        deck += &format!("{}, {:e}, 0, 0\n", i + 1, l * i as f64 / n as f64);
    }
    deck += &format!("*Element, type={etype}, elset=BEAM\n");
    for i in 0..n {
        deck += &format!("{}, {}, {}\n", i + 1, i + 1, i + 2);
    }
    // n1 = (0, 0, -1) (ABAQUS's planar default): bending in the x-y plane for both types.
    deck += "*Beam Section, elset=BEAM, material=STEEL, section=RECT\n0.02, 0.02\n0., 0., -1.\n";
    deck += STEEL;
    deck += "*Nset, nset=TIP\n21\n*Boundary\n1, ENCASTRE\n";
    deck += "*Initial Conditions, type=VELOCITY\n";
    for i in 1..=n {
        let x = l * i as f64 / n as f64;
        deck += &format!("{}, 2, {:e}\n", i + 1, 0.01 * (x / l).powi(2));
    }
    deck += "*Step, name=free\n*Dynamic, Explicit\n, 0.25\n*Output, history, time interval=2e-5\n*Node Output, nset=TIP\nU2\n*End Step\n";
    let dir = out_dir(&format!("cantilever_{etype}"));
    let out = run_deck(&deck, &dir, "cantilever", 1);
    assert!(out.aborted.is_none());
    let h = Table::read(&dir.join("history.csv"));
    let z: Vec<f64> = zero_crossings(&h.time(), &h.column("U2:N21"))
        .into_iter()
        .filter(|&t| t > 1e-3)
        .collect();
    (z.len() - 1) as f64 / (2.0 * (z[z.len() - 1] - z[0]))
}

/// Euler-Bernoulli first frequency of a cantilever: (1.8751^2 / (2 pi L^2)) sqrt(EI / rho A),
/// square 20 mm steel section, L = 1 m: I = 1.3333e-8 m^4 -> 16.79 Hz. Slenderness 173, so
/// the Timoshenko correction (shear and rotary inertia) is below 0.1 %.
fn euler_bernoulli_f1() -> f64 {
    let (e, rho, a, i, l) = (
        2.1e11_f64,
        7800.0_f64,
        4e-4_f64,
        0.02_f64.powi(4) / 12.0,
        1.0_f64,
    );
    1.875104_f64.powi(2) / (2.0 * std::f64::consts::PI * l * l) * (e * i / (rho * a)).sqrt()
}

#[test]
fn b21_cantilever_first_frequency() {
    let f = cantilever_frequency("B21");
    let exact = euler_bernoulli_f1();
    // Within 2 % (issue 2).
    assert!(
        ((f - exact) / exact).abs() < 0.02,
        "B21 f1 {f} Hz vs {exact} Hz"
    );
}

#[test]
fn b31_cantilever_first_frequency() {
    let f = cantilever_frequency("B31");
    let exact = euler_bernoulli_f1();
    assert!(
        ((f - exact) / exact).abs() < 0.02,
        "B31 f1 {f} Hz vs {exact} Hz"
    );
}

/// A B21 cantilever (1 m, 8 elements, RECT 0.034 x 0.087: the joint bar's section) under a
/// tip load P brought to rest: the history's `MISES` of each element is ABAQUS's, at the
/// integration point (the element's midpoint x_m), M(x_m) c / I with M(x) = P (L - x); the
/// railfe-only `MISESEND` is the root-side end's, M(x_0) c / I.
///
/// Quasi-static by construction: the load is a smooth step over 0.1 s (7 periods of the
/// first mode, f1 = 1.8751^2/(2 pi L^2) sqrt(E b^2/(12 rho)) = 72.9 Hz) and held 0.1 s under
/// mass-proportional damping alpha = 2 omega_1 = 916 1/s (critical for mode 1, decaying
/// every mode at least as e^(-alpha t/2) = e^(-46) over the hold). At rest the explicit
/// update is static equilibrium, and the cantilever is statically determinate, so the
/// section forces are the statics' exactly: the tolerance, 1e-6, is round-off with margin.
#[test]
fn b21_cantilever_mises_is_the_integration_points_m_c_over_i() {
    let (l, n, p) = (1.0_f64, 8usize, 2e4_f64);
    let (a, b) = (0.034_f64, 0.087_f64);
    let (i, c) = (a * b.powi(3) / 12.0, 0.5 * b);
    let alpha = 2.0 * 2.0 * std::f64::consts::PI * 1.875104_f64.powi(2)
        / (2.0 * std::f64::consts::PI * l * l)
        * (2.1e11 * b * b / (12.0 * 7800.0)).sqrt();
    let mut deck = String::from("*Heading\ncantilever under a tip load\n*Node\n");
    for k in 0..=n {
        deck += &format!("{}, {:e}, 0\n", k + 1, l * k as f64 / n as f64);
    }
    deck += "*Element, type=B21, elset=BEAM\n";
    for k in 0..n {
        deck += &format!("{}, {}, {}\n", k + 1, k + 1, k + 2);
    }
    deck += &format!(
        "*Beam Section, elset=BEAM, material=STEEL, section=RECT\n{a}, {b}\n0., 0., -1.\n"
    );
    deck += STEEL;
    deck += &format!(
        "*Nset, nset=TIP\n{}\n*Boundary\n1, ENCASTRE\n\
         *Amplitude, name=RAMP, definition=SMOOTH STEP\n0., 0., 0.1, 1.\n\
         *Step, name=load\n*Dynamic, Explicit\n, 0.2\n*Global Damping, alpha={alpha:.6e}\n\
         *Cload, amplitude=RAMP\nTIP, 2, {p:e}\n\
         *Output, history, time interval=1e-3\n*Element Output, elset=BEAM\nMISES, MISESEND\n\
         *End Step\n",
        n + 1
    );
    let dir = out_dir("cantilever_stress");
    let out = run_deck(&deck, &dir, "cantilever", 1);
    assert!(out.aborted.is_none());
    let h = Table::read(&dir.join("history.csv"));
    let last = |name: &str| *h.column(name).last().unwrap();
    let le = l / n as f64;
    let shear = 3f64.sqrt() * 1.5 * p / (a * b);
    for k in 0..n {
        let x0 = k as f64 * le;
        let mid = (p * (l - x0 - 0.5 * le) * c / i).max(shear);
        let end = (p * (l - x0) * c / i).max(shear);
        let (m, me) = (
            last(&format!("MISES:E{}", k + 1)),
            last(&format!("MISESEND:E{}", k + 1)),
        );
        assert!(
            (m - mid).abs() < 1e-6 * mid,
            "E{}: MISES {m} vs M(x_m) c / I = {mid}",
            k + 1
        );
        assert!(
            (me - end).abs() < 1e-6 * end,
            "E{}: MISESEND {me} vs M(x_0) c / I = {end}",
            k + 1
        );
    }
}

#[test]
fn bent_hex_cantilever_conserves_energy_and_keeps_hourglass_energy_small() {
    // 0.5 m x 0.05 m x 0.05 m steel cantilever, 20 x 4 x 4 C3D8R (four elements through the
    // thickness, the usual minimum for bending with one-point elements), clamped at x = 0, tip load
    // 2 kN in y ramped by a smooth step over 2 ms and held; no bulk viscosity so that the run
    // is undamped and ETOTAL must stay constant.
    let deck = format!(
        "*Heading\nbent hex\n{}{}*Solid Section, elset=ALL, material=STEEL\n*Amplitude, name=RAMP, definition=SMOOTH STEP\n0, 0, 2e-3, 1\n*Step, name=bend\n*Dynamic, Explicit\n, 4e-3\n*Bulk Viscosity\n0., 0.\n*Boundary\nX0, ENCASTRE\n*Cload, amplitude=RAMP\nX1, 2, 80.0\n*Output, history, time interval=1e-5\n*Energy Output\nALLIE, ALLAE, ALLSE, ALLKE, ALLWK, ETOTAL\n*End Step\n",
        hex_grid("C3D8R", [20, 4, 4], [0.5, 0.05, 0.05]),
        STEEL
    );
    let dir = out_dir("bent_hex");
    let out = run_deck(&deck, &dir, "bent", 1);
    assert!(out.aborted.is_none());
    // Undamped: energy balance within 0.5 % (issue 2).
    assert!(
        out.summary.max_energy_error < 0.005,
        "energy error {}",
        out.summary.max_energy_error
    );
    let e = Table::read(&dir.join("energy.csv"));
    let allie = e.column("ALLIE");
    let allae = e.column("ALLAE");
    let last = allie.len() - 1;
    assert!(allie[last] > 0.0);
    // Hourglass energy below 5 % of internal energy (issue 2; ABAQUS's usual health check).
    assert!(
        allae[last] < 0.05 * allie[last],
        "ALLAE {} vs ALLIE {}",
        allae[last],
        allie[last]
    );
}

#[test]
fn stable_increment_of_a_cube_is_its_breathing_limit() {
    // One free 0.1 m steel cube. The L / c_d estimate (volume / largest face = L) is not
    // stable for it: its highest mode is the breathing mode, omega = (2 / L) sqrt((3 lambda +
    // 2 mu) / rho), 1.362 x 2 c_d / L for nu = 0.3 (time_increment::hex_max_frequency), and a
    // one-element-thick block run at 0.85 L / c_d blows up in that mode (tests/contact.rs
    // slides such a block). railfe therefore uses 2 / omega_max of the element:
    // dt = 0.9 x factor x L / c_d with factor = sqrt((lambda + 2 mu) / (3 lambda + 2 mu)) =
    // 0.7343, within 1 %; with the default bulk viscosity b1 = 0.06 the breathing mode is
    // damped at xi = 3 b1 factor and dt is multiplied by sqrt(1 + xi^2) - xi (ABAQUS Theory
    // Manual, stability limit with damping).
    let (e, nu) = (2.1e11_f64, 0.3_f64);
    let lambda = e * nu / ((1.0 + nu) * (1.0 - 2.0 * nu));
    let mu = e / (2.0 * (1.0 + nu));
    let factor = ((lambda + 2.0 * mu) / (3.0 * lambda + 2.0 * mu)).sqrt();
    let xi = 3.0 * 0.06 * factor;
    for (bulk, damping) in [("0., 0.", 1.0), ("0.06, 1.2", (1.0 + xi * xi).sqrt() - xi)] {
        let deck = format!(
            "*Heading\ncube\n{}{}*Solid Section, elset=ALL, material=STEEL\n*Step\n*Dynamic, Explicit\n, 1e-5\n*Bulk Viscosity\n{bulk}\n*End Step\n",
            hex_grid("C3D8R", [1, 1, 1], [0.1, 0.1, 0.1]),
            STEEL
        );
        let dir = out_dir("cube_dt");
        let path = dir.join("cube.inp");
        std::fs::write(&path, deck).unwrap();
        let model = railfe::deck::read(&path).unwrap();
        let (engine, state) = railfe::engine::prepare(&model).unwrap();
        let (dt, _) = railfe::run::first_step_increment(&engine, &state, &model, 0.9).unwrap();
        let exact = 0.9 * factor * 0.1 / steel_cd() * damping;
        assert!(
            ((dt - exact) / exact).abs() < 0.01,
            "dt {dt:e} vs {exact:e}"
        );
    }
}

#[test]
fn thread_count_does_not_change_results() {
    // The same deck on 1 and 2 threads gives byte-identical history.csv (deterministic
    // element loops and reductions).
    let deck = format!(
        "*Heading\nthreads\n{}{}*Solid Section, elset=ALL, material=STEEL\n*Step\n*Dynamic, Explicit\n, 2e-5\n*Boundary\nZ0, ENCASTRE\n*Boundary, type=VELOCITY\nZ1, 1, 3, 1.0\n*Output, history, frequency=5\n*Element Output, elset=ALL, reduce=MAX\nMISES\n*Node Output, nset=Z1, reduce=MEAN\nRF1\n*Energy Output\n*End Step\n",
        hex_grid("C3D8R", [12, 12, 14], [0.12, 0.12, 0.14]),
        STEEL
    );
    let d1 = out_dir("threads_1");
    let d2 = out_dir("threads_2");
    run_deck(&deck, &d1, "t", 1);
    run_deck(&deck, &d2, "t", 2);
    let h1 = std::fs::read(d1.join("history.csv")).unwrap();
    let h2 = std::fs::read(d2.join("history.csv")).unwrap();
    assert!(h1.len() > 100);
    assert!(h1 == h2, "history.csv differs between 1 and 2 threads");
}

#[test]
fn rigid_wheel_rolls_with_prescribed_velocity_and_spin() {
    // A planar rigid wheel (R2D2 polygon of radius 0.46 m, 500 kg on its reference node) is
    // driven at V = 33.33 m/s and w = -V / R (rolling to +x). After t = 0.05 s the centre has
    // moved V t and every rim node has turned by w t exactly (rigid bodies rotate exactly).
    let (r, v, n) = (0.46_f64, 33.33_f64, 24usize);
    let w = -v / r;
    let mut deck = String::from("*Heading\nwheel\n*Node\n1, 0, 0, 0\n");
    for i in 0..n {
        let a = 2.0 * std::f64::consts::PI * i as f64 / n as f64;
        deck += &format!("{}, {:e}, {:e}, 0\n", i + 2, r * a.cos(), r * a.sin());
    }
    deck += "*Element, type=R2D2, elset=RIM\n";
    for i in 0..n {
        deck += &format!("{}, {}, {}\n", i + 1, i + 2, (i + 1) % n + 2);
    }
    deck += "*Element, type=MASS, elset=WM\n100, 1\n*Mass, elset=WM\n500.\n*Element, type=ROTARYI, elset=WI\n101, 1\n*Rotary Inertia, elset=WI\n0, 0, 52.9\n";
    deck += "*Nset, nset=CENTRE\n1\n*Nset, nset=RIM0\n2\n*Rigid Body, ref node=1, elset=RIM\n";
    deck += &format!("*Step\n*Dynamic, Explicit, direct user control\n1e-5, 0.05\n*Boundary, type=VELOCITY\nCENTRE, 1, 1, {v}\nCENTRE, 2, 2, 0.\nCENTRE, 6, 6, {w}\n*Output, history, frequency=100\n*Node Output, nset=RIM0\nU1, U2\n*Node Output, nset=CENTRE\nU1, UR3\n*End Step\n");
    let dir = out_dir("rigid_wheel");
    let out = run_deck(&deck, &dir, "wheel", 1);
    assert!(out.aborted.is_none());
    let h = Table::read(&dir.join("history.csv"));
    let t = *h.time().last().unwrap();
    let ux = *h.column("U1:N1").last().unwrap();
    assert!(
        (ux - v * t).abs() < 1e-9 * v * t,
        "centre moved {ux} vs {}",
        v * t
    );
    let angle = w * t;
    let (x, y) = (r * angle.cos() + v * t, r * angle.sin());
    let (u1, u2) = (
        *h.column("U1:N2").last().unwrap(),
        *h.column("U2:N2").last().unwrap(),
    );
    // Exact rotation: round-off only (1e-9 m on a 0.46 m wheel).
    assert!(
        (r + u1 - x).abs() < 1e-9 && (u2 - y).abs() < 1e-9,
        "rim node at ({}, {}) vs ({x}, {y})",
        r + u1,
        u2
    );
    let ur3 = *h.column("UR3:N1").last().unwrap();
    assert!((ur3 - angle).abs() < 1e-9);
}

#[test]
fn mass_on_a_spring_under_gravity_oscillates_about_the_static_deflection() {
    // GRAV on a point mass m = 10 kg hanging on k = 1e4 N/m, released from the unstretched
    // position: u(t) = -(m g / k)(1 - cos(w t)); the mean over whole periods is the static
    // deflection m g / k = 9.81 mm, and the largest excursion twice that.
    let deck = "*Heading\ngravity\n*Node\n1, 0, 0, 0\n2, 0, -1, 0\n*Element, type=SPRINGA, elset=S\n1, 1, 2\n*Element, type=MASS, elset=M\n2, 2\n*Spring, elset=S\n1e4\n*Mass, elset=M\n10.\n*Nset, nset=BOB\n2\n*Boundary\n1, ENCASTRE\n2, 1, 1\n2, 3, 3\n*Step\n*Dynamic, Explicit, direct user control\n1e-4, 0.5960752\n*Dload\n, GRAV, 9.81, 0., -1., 0.\n*Output, history, frequency=1\n*Node Output, nset=BOB\nU2\n*End Step\n";
    let dir = out_dir("gravity_spring");
    let out = run_deck(deck, &dir, "g", 1);
    assert!(out.aborted.is_none());
    let h = Table::read(&dir.join("history.csv"));
    let u = h.column("U2:N2");
    let static_deflection = 10.0 * 9.81 / 1e4;
    let mean = u.iter().sum::<f64>() / u.len() as f64;
    // The step is three periods, 3 x 2 pi sqrt(m/k) = 0.596075 s: the mean over it is the
    // static deflection, within 0.5 %.
    assert!(
        (mean + static_deflection).abs() < 0.005 * static_deflection,
        "mean {mean}"
    );
    let min = u.iter().cloned().fold(0.0, f64::min);
    assert!(
        (min + 2.0 * static_deflection).abs() < 0.005 * 2.0 * static_deflection,
        "min {min}"
    );
}
