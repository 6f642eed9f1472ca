//! Contact through the whole engine: friction, Hertz wheel-rail contact.

mod common;
use common::*;

/// Zhai's Hertz constant for a 0.46 m wheel, C_H = (3.86 R^-0.115 x 1e-8)^-1.5.
fn c_h() -> f64 {
    (3.86 * 0.46_f64.powf(-0.115) * 1e-8).powf(-1.5)
}

#[test]
fn a_block_sliding_on_a_rigid_plane_stops_after_v0_squared_over_2_mu_g() {
    // A 0.1 x 0.1 x 0.05 m steel block (2 x 2 x 1 C3D8R) resting on a rigid R3D4 plane,
    // gravity 9.81 m/s2, launched at 1 m/s along x, Coulomb friction mu = 0.3 (penalty
    // stick). Newton: deceleration mu g = 2.943 m/s2, stopping distance v0^2 / (2 mu g) =
    // 0.16990 m after v0 / (mu g) = 0.3398 s; within 1 % (issue 4).
    let deck = format!(
        "*Heading\nsliding block\n{}*Node\n1001, -1, -1, 0\n1002, 2, -1, 0\n1003, 2, 1, 0\n1004, -1, 1, 0\n1005, 0.5, 0, 0\n*Element, type=R3D4, elset=PLANE\n1001, 1001, 1002, 1003, 1004\n*Nset, nset=PLANE-REF\n1005\n*Rigid Body, ref node=PLANE-REF, elset=PLANE\n*Element, type=MASS, elset=PM\n1005, 1005\n*Mass, elset=PM\n1000.\n*Surface, name=FLOOR, type=ELEMENT\nPLANE, SPOS\n*Surface, name=BOTTOM, type=NODE\nZ0\n*Surface Interaction, name=ROUGH\n*Friction\n0.3\n*Surface Behavior, pressure-overclosure=HARD\n*Contact Pair, interaction=ROUGH, mechanical constraint=PENALTY, cpset=SLIDE\nBOTTOM, FLOOR\n*Solid Section, elset=ALL, material=STEEL\n{STEEL}*Nset, nset=BLOCK, generate\n1, 18, 1\n*Initial Conditions, type=VELOCITY\nBLOCK, 1, 1.0\n*Step\n*Dynamic, Explicit\n, 0.45\n*Boundary\nPLANE-REF, ENCASTRE\n*Dload\nALL, GRAV, 9.81, 0., 0., -1.\n*Output, history, frequency=1\n*Node Output, nset=BLOCK, reduce=MEAN\nU1, V1\n*Contact Output, cpset=SLIDE\nCFN, CFS\n*Energy Output\n*End Step\n",
        hex_grid("C3D8R", [2, 2, 1], [0.1, 0.1, 0.05]),
    );
    let dir = out_dir("sliding_block");
    let out = run_deck(&deck, &dir, "slide", 1);
    assert!(out.aborted.is_none());
    let h = Table::read(&dir.join("history.csv"));
    let (mu, g) = (0.3, 9.81);
    let u = h.column("U1:mean(BLOCK)");
    let distance = u[u.len() - 1];
    let exact = 1.0 / (2.0 * mu * g);
    assert!(
        ((distance - exact) / exact).abs() < 0.01,
        "stopped after {distance} m vs {exact} m"
    );
    // The normal force carries the weight: its time average over the slide (every
    // increment, so the 7 kHz contact vibration is not aliased) is rho V g = 7800 x 5e-4 x
    // 9.81 = 38.26 N within 1 %; while sliding the friction force is mu times it.
    let cfn = h.column("CFN:SLIDE");
    let cfs = h.column("CFS:SLIDE");
    let t = h.time();
    let sliding: Vec<usize> = (1..t.len())
        .filter(|&i| t[i] > 0.05 && t[i] < 0.3)
        .collect();
    let span = t[sliding[sliding.len() - 1]] - t[sliding[0]];
    let impulse = |f: &[f64]| {
        sliding
            .windows(2)
            .map(|w| 0.5 * (f[w[0]] + f[w[1]]) * (t[w[1]] - t[w[0]]))
            .sum::<f64>()
    };
    let weight = 7800.0 * 5e-4 * g;
    let mean_n = impulse(&cfn) / span;
    assert!(
        ((mean_n - weight) / weight).abs() < 0.01,
        "CFN {mean_n} vs {weight}"
    );
    let mean_s = impulse(&cfs) / span;
    assert!(
        ((mean_s - mu * weight) / (mu * weight)).abs() < 0.01,
        "CFS {mean_s} vs {}",
        mu * weight
    );
    // Friction dissipates the kinetic energy: the balance holds to 1 %.
    assert!(
        out.summary.max_energy_error < 0.01,
        "energy error {}",
        out.summary.max_energy_error
    );
}

/// A planar rigid wheel (24-gon of radius 0.46 m, 500 kg) touching a rigid rail line at
/// y = 0 with HERTZ contact; `extra` adds loads, dashpots and initial conditions.
fn wheel_on_rigid_rail(extra: &str, step: &str, name: &str) -> Table {
    let (table, energy_error) = wheel_run(extra, step, name);
    // Energy balance within 1 % (issue 4): the Hertz spring stores what the load or the
    // impact puts in.
    assert!(energy_error < 0.01, "energy error {energy_error}");
    table
}

fn wheel_run(extra: &str, step: &str, name: &str) -> (Table, f64) {
    let r = 0.46_f64;
    let mut deck = String::from("*Heading\nhertz\n*Node\n1, 0, 0.46\n");
    for i in 0..24 {
        let a = 2.0 * std::f64::consts::PI * i as f64 / 24.0 - std::f64::consts::FRAC_PI_2;
        deck += &format!("{}, {:e}, {:e}\n", i + 2, r * a.cos(), r + r * a.sin());
    }
    deck += "*Element, type=R2D2, elset=RIM\n";
    for i in 0..24 {
        deck += &format!("{}, {}, {}\n", i + 1, i + 2, (i + 1) % 24 + 2);
    }
    deck += "*Element, type=MASS, elset=WM\n100, 1\n*Mass, elset=WM\n500.\n*Element, type=ROTARYI, elset=WI\n101, 1\n*Rotary Inertia, elset=WI\n0, 0, 52.9\n*Nset, nset=WHEEL\n1\n*Rigid Body, ref node=WHEEL, elset=RIM\n";
    deck += "*Node\n50, -1, 0\n51, 1, 0\n52, 0, -0.1\n*Element, type=R2D2, elset=RAIL\n50, 50, 51\n*Nset, nset=RAIL-REF\n52\n*Rigid Body, ref node=RAIL-REF, elset=RAIL\n*Element, type=MASS, elset=RM\n102, 52\n*Mass, elset=RM\n1000.\n";
    deck += &format!("*Surface, name=TREAD, type=ELEMENT\nRIM, SPOS\n*Surface, name=HEAD, type=ELEMENT\nRAIL, SPOS\n*Surface Interaction, name=WR\n*Surface Behavior, pressure-overclosure=HERTZ\n{:e}\n*Contact Pair, interaction=WR, cpset=WR\nTREAD, HEAD\n", c_h());
    deck += extra;
    deck += step;
    let dir = out_dir(name);
    let out = run_deck(&deck, &dir, "hertz", 1);
    assert!(out.aborted.is_none(), "{:?}", out.aborted);
    (
        Table::read(&dir.join("history.csv")),
        out.summary.max_energy_error,
    )
}

#[test]
fn a_wheel_pressed_on_a_rail_settles_at_the_hertz_penetration() {
    // 125 kN on the wheel, ramped by a smooth step over 20 ms (six periods of the wheel on
    // its Hertz spring, so the loading is quasi-static and leaves almost no vibration):
    // delta = (P / C_H)^(2/3) = 105.5 um for C_H = 1.153e11, within 1 % (issue 4), averaged
    // over the last 10 ms of the hold; the contact force carries the load.
    let extra = "*Amplitude, name=RAMP, definition=SMOOTH STEP\n0, 0, 0.02, 1\n";
    let step = "*Step\n*Dynamic, Explicit, direct user control\n1e-5, 0.04\n*Boundary\nRAIL-REF, 1, 6\nWHEEL, 1, 1\nWHEEL, 6, 6\n*Cload, amplitude=RAMP\nWHEEL, 2, -125000.\n*Output, history, time interval=1e-4\n*Node Output, nset=WHEEL\nU2\n*Contact Output, cpset=WR\nCFN, COPEN\n*End Step\n";
    let h = wheel_on_rigid_rail(extra, step, "hertz_static");
    let t = h.time();
    let hold: Vec<usize> = (0..t.len()).filter(|&i| t[i] >= 0.03).collect();
    let mean = |c: &[f64]| hold.iter().map(|&i| c[i]).sum::<f64>() / hold.len() as f64;
    let delta = -mean(&h.column("U2:N1"));
    let exact = (125e3 / c_h()).powf(2.0 / 3.0);
    assert!(
        ((delta - exact) / exact).abs() < 0.01,
        "delta {delta:e} vs {exact:e}"
    );
    let f = mean(&h.column("CFN:WR"));
    assert!(((f - 125e3) / 125e3).abs() < 0.01, "CFN {f}");
    // COPEN is the kernel's opening: on a rigid rail the wheel started touching it, so at
    // every row it is the wheel centre's height change U2 (-delta while they overlap) (to the
    // rounding of the 0.46 m radius: 1e-12 m), and its hold mean is -(P / C_H)^(2/3).
    let (copen, u2) = (h.column("COPEN:WR"), h.column("U2:N1"));
    for (c, u) in copen.iter().zip(&u2) {
        assert!((c - u).abs() < 1e-12, "COPEN {c} vs U2 {u}");
    }
    assert!(((-mean(&copen) - exact) / exact).abs() < 0.01);
}

#[test]
fn a_wheel_dropped_on_a_rail_peaks_at_the_hertz_impact_force() {
    // The wheel arrives at 0.5 m/s (initial velocity, just touching): the Hertz impact of a
    // 500 kg mass on a fixed support peaks at F = C_H ((5 m v^2) / (4 C_H))^(3/5)
    // (REFERENCE.md; energy 0.5 m v^2 = 0.4 C_H delta^2.5), within 1 % (issue 4).
    let extra = "*Initial Conditions, type=VELOCITY\nWHEEL, 2, -0.5\n";
    // Rigid bodies only: the increment is given (1 us, 1/1000 of the impact duration).
    let step = "*Step\n*Dynamic, Explicit, direct user control\n1e-6, 2e-3\n*Boundary\nRAIL-REF, 1, 6\nWHEEL, 1, 1\nWHEEL, 6, 6\n*Output, history, frequency=1\n*Contact Output, cpset=WR\nCFN\n*End Step\n";
    let h = wheel_on_rigid_rail(extra, step, "hertz_impact");
    let peak = h.column("CFN:WR").iter().cloned().fold(0.0, f64::max);
    let (m, v, c) = (500.0_f64, 0.5_f64, c_h());
    let exact = c * (5.0 * m * v * v / (4.0 * c)).powf(0.6);
    assert!(
        ((peak - exact) / exact).abs() < 0.01,
        "peak {peak} vs {exact}"
    );
}

#[test]
fn an_initial_overclosure_is_reported_and_rejected() {
    // A node 1 mm below a rigid plane at the start: railfe names it and its depth and does
    // not run (issue 4: never a silent jump).
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/decks/initial_overclosure.inp");
    let model = railfe::deck::read(&path).unwrap();
    let err = railfe::engine::prepare(&model)
        .err()
        .expect("the overclosure is rejected");
    let text = err.to_string();
    assert!(text.contains("initial_overclosure.inp:28"), "{text}");
    assert!(text.contains("N10 by 1.000e-3"), "{text}");
}
