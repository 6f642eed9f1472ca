//! A rigid wheel rolling at constant speed along a B21 rail on discrete spring-dashpot pads
//! (issue 4): the static load is carried (at every increment when rolling slowly, on
//! average at 33 m/s where the pads' passing excites the track), a cosine dip gives P1
//! then P2, and a wheel free to turn is spun up by friction and then rolls.
//!
//! The track: the source deck's I section (0.07401, 0.17, 0.146, 0.07, 0.028, 0.049, 0.0165)
//! in steel, 9.6 m of B21 elements of 0.05 m, on pads at every 0.6 m (x = 0.3 + 0.6 k):
//! a SPRINGA of 100 MN/m and a DASHPOTA of 15 kNs/m in parallel to a fixed ground node
//! 0.2 m below, no sleeper mass (the simplest discretely supported rail). Both rail ends
//! pinned (dofs 1, 2). The wheel: a 36-gon R2D2 rim of radius 0.46 m on a rigid body with
//! MASS 500 kg and ROTARYI 52.9 kg m^2, touching the rail top (y = h - l = 0.09599 m) at
//! x = 2.4 m (mid-span). HERTZ contact with Zhai's constant for R = 0.46 m.
//!
//! Step 1 (settle, 0.06 s): the wheel stands (dofs 1 and 6 held), 125 kN on dof 2 ramped by
//! a smooth step over 0.04 s (3.4 periods of the 86 Hz wheel-on-track mode, so little
//! vibration is left), then held; the pad dashpots damp the rest.
//! Step 2 (roll, 0.154 s): velocity boundaries V = 33.33 m/s on dof 1 and -V/R on dof 6
//! (or dof 6 free, `Turning`),
//! ramped up by a smooth step over the first 20 ms
//! (pure rolling: the contact point has no slip velocity), dof 2 free; the wheel rolls from
//! x = 2.4 m to 7.2 m.

mod common;
use common::*;

const V: f64 = 33.33;
const R: f64 = 0.46;
const LOAD: f64 = 125e3;
const X_START: f64 = 2.4;
const SETTLE: f64 = 0.06;
/// The velocity boundaries are ramped by a smooth step over ACCELERATE (a jump from rest is
/// an impulse whose work the trapezoidal rule cannot measure); the wheel then lags a
/// constant-speed wheel by V x ACCELERATE / 2.
const ACCELERATE: f64 = 0.02;
const ROLL: f64 = 0.144 + 0.5 * ACCELERATE;
const SPACING: f64 = 0.6;
/// Wheel rotary inertia, m R^2 / 2 for a 500 kg disc of 0.46 m (kg m^2).
const INERTIA: f64 = 52.9;

/// How the wheel turns in the rolling step.
#[derive(Clone, Copy, PartialEq)]
enum Turning {
    /// Angular velocity prescribed, -V/R (pure rolling, the source deck's way).
    Prescribed,
    /// Rotation free from rest: friction spins the wheel up.
    FreeFromRest,
    /// Prescribed while accelerating, then free for a third step of FREE_ROLL.
    FreeAfterSpinUp,
}

#[derive(Clone, Copy)]
struct Case {
    v: f64,
    mu: f64,
    dip: Option<(f64, f64, f64)>,
    turning: Turning,
    /// Rolling step length.
    roll: f64,
}

/// Length of the free-rolling step: 1.67 m at V, ending before the last pad (9.3 m).
const FREE_ROLL: f64 = 0.05;

impl Case {
    fn prescribed(v: f64, mu: f64, dip: Option<(f64, f64, f64)>) -> Self {
        Case {
            v,
            mu,
            dip,
            turning: Turning::Prescribed,
            roll: ROLL,
        }
    }
}

fn deck(case: Case) -> String {
    let Case { v, mu, dip, .. } = case;
    let length = 9.6;
    let n_el = 192;
    let top = 0.17 - 0.07401;
    let mut d = String::from("*Heading\nrolling wheel\n*Node\n");
    for i in 0..=n_el {
        d += &format!("{}, {:.12e}, 0.\n", i + 1, length * i as f64 / n_el as f64);
    }
    d += "*Element, type=B21, elset=RAIL\n";
    for i in 0..n_el {
        d += &format!("{}, {}, {}\n", i + 1, i + 1, i + 2);
    }
    d += "*Beam Section, elset=RAIL, material=STEEL, section=I\n\
          0.07401, 0.17, 0.146, 0.07, 0.028, 0.049, 0.0165\n0., 0., -1.\n";
    d += STEEL;
    // Pads: rail node at x = 0.3 + 0.6 k is node 7 + 12 k; ground nodes 1001 + k.
    let pads = 16;
    let mut ground = String::from("*Node\n");
    let mut springs = String::from("*Element, type=SPRINGA, elset=PADS\n");
    let mut dashpots = String::from("*Element, type=DASHPOTA, elset=PADD\n");
    for k in 0..pads {
        let x = 0.3 + SPACING * k as f64;
        ground += &format!("{}, {:.12e}, -0.2\n", 1001 + k, x);
        springs += &format!("{}, {}, {}\n", 1001 + k, 7 + 12 * k, 1001 + k);
        dashpots += &format!("{}, {}, {}\n", 2001 + k, 7 + 12 * k, 1001 + k);
    }
    d += &ground;
    d += &springs;
    d += &dashpots;
    d += "*Spring, elset=PADS\n1e8\n*Dashpot, elset=PADD\n15000.\n";
    d += &format!("*Nset, nset=GROUND, generate\n1001, {}, 1\n", 1000 + pads);
    d += &format!("*Nset, nset=RAILENDS\n1, {}\n", n_el + 1);
    // The wheel, touching the rail top at x = X_START.
    let c = [X_START, top + R];
    d += &format!("*Node\n5000, {:.12e}, {:.12e}\n", c[0], c[1]);
    let sides = 36;
    for i in 0..sides {
        let a = 2.0 * std::f64::consts::PI * i as f64 / sides as f64;
        d += &format!(
            "{}, {:.12e}, {:.12e}\n",
            5001 + i,
            c[0] + R * a.cos(),
            c[1] + R * a.sin()
        );
    }
    d += "*Element, type=R2D2, elset=RIM\n";
    for i in 0..sides {
        d += &format!("{}, {}, {}\n", 5001 + i, 5001 + i, 5001 + (i + 1) % sides);
    }
    d += &format!(
        "*Element, type=MASS, elset=WM\n6000, 5000\n*Mass, elset=WM\n500.\n\
         *Element, type=ROTARYI, elset=WI\n6001, 5000\n*Rotary Inertia, elset=WI\n0, 0, {INERTIA}\n\
         *Nset, nset=WHEEL\n5000\n*Rigid Body, ref node=WHEEL, elset=RIM\n"
    );
    let friction = if mu > 0.0 {
        format!("*Friction\n{mu}\n")
    } else {
        String::new()
    };
    d += &format!(
        "*Surface, name=TREAD, type=ELEMENT\nRIM, SPOS\n\
         *Surface, name=HEAD, type=ELEMENT\nRAIL, SPOS\n\
         *Surface Interaction, name=WRI\n{friction}\
         *Surface Behavior, pressure-overclosure=HERTZ, wheel radius={R}\n\
         *Contact Pair, interaction=WRI, mechanical constraint=PENALTY, cpset=WR\nTREAD, HEAD\n"
    );
    if let Some((depth, wavelength, start)) = dip {
        d += &format!(
            "*Rail Irregularity, type=COSINE DIP, pair=WR\n{depth}, {wavelength}, {start}\n"
        );
    }
    d += "*Boundary\nGROUND, 1, 2\nRAILENDS, 1, 2\n";
    let spin = match case.turning {
        Turning::FreeFromRest => String::new(),
        _ => format!("WHEEL, 6, 6, {}\n", -v / R),
    };
    d += &format!(
        "*Amplitude, name=RAMP, definition=SMOOTH STEP, time=TOTAL TIME\n0, 0, 0.04, 1\n\
         *Amplitude, name=ACC, definition=SMOOTH STEP\n0, 0, {ACCELERATE}, 1\n\
         *Step, name=settle\n*Dynamic, Explicit\n, {SETTLE}\n\
         *Boundary\nWHEEL, 1, 1\nWHEEL, 6, 6\n\
         *Cload, amplitude=RAMP\nWHEEL, 2, -{LOAD}\n\
         *Output, history, frequency=1\n*Node Output, nset=WHEEL\nU1, U2, VR3\n\
         *Contact Output, cpset=WR\nCFN, CFS\n*Energy Output\n*End Step\n\
         *Step, name=roll\n*Dynamic, Explicit\n, {}\n\
         *Boundary, type=VELOCITY, amplitude=ACC, op=NEW\nWHEEL, 1, 1, {v}\n{spin}*End Step\n",
        case.roll
    );
    if case.turning == Turning::FreeAfterSpinUp {
        // Release the rotation: only the forward speed stays prescribed (held at V).
        d += &format!(
            "*Step, name=free roll\n*Dynamic, Explicit\n, {FREE_ROLL}\n\
             *Boundary, type=VELOCITY, op=NEW\nWHEEL, 1, 1, {v}\n*End Step\n"
        );
    }
    d
}

struct Run {
    t: Vec<f64>,
    cfn: Vec<f64>,
    cfs: Vec<f64>,
    spin: Vec<f64>,
    allfd: Vec<f64>,
    energy_error: f64,
    wall: f64,
}

fn run(name: &str, case: Case) -> Run {
    let dir = out_dir(name);
    let start = std::time::Instant::now();
    let out = run_deck(&deck(case), &dir, "wheel", 2);
    let wall = start.elapsed().as_secs_f64();
    assert!(out.aborted.is_none(), "{:?}", out.aborted);
    let h = Table::read(&dir.join("history.csv"));
    Run {
        t: h.time(),
        cfn: h.column("CFN:WR"),
        cfs: h.column("CFS:WR"),
        spin: h.column("VR3:N5000"),
        allfd: h.column("ALLFD"),
        energy_error: out.summary.max_energy_error,
        wall,
    }
}

/// Time (total) at which the wheel centre is at x (after the acceleration).
fn time_at(x: f64) -> f64 {
    SETTLE + 0.5 * ACCELERATE + (x - X_START) / V
}

/// Trapezoidal mean of y over [a, b] (samples every increment).
fn mean_over(t: &[f64], y: &[f64], a: f64, b: f64) -> f64 {
    let mut area = 0.0;
    let mut span = 0.0;
    for i in 1..t.len() {
        if t[i - 1] >= a && t[i] <= b {
            area += 0.5 * (y[i - 1] + y[i]) * (t[i] - t[i - 1]);
            span += t[i] - t[i - 1];
        }
    }
    area / span
}

#[test]
fn rolling_on_a_flat_rail_carries_the_static_load_on_average() {
    let r = run("rolling_flat", Case::prescribed(V, 0.0, None));
    // Over five sleeper bays from x = 3.3 m (0.9 m after the start, well past the start
    // transient's 27 ms) the vertical momentum of the wheel returns to its value (steady
    // periodic motion at the sleeper-passing frequency V / 0.6 = 55.6 Hz): the impulse
    // balance m dv = (F - P) T makes the time-mean contact force the load, 125 kN within
    // 1 % (issue 4).
    let (a, b) = (time_at(3.3), time_at(3.3 + 5.0 * SPACING));
    let mean = mean_over(&r.t, &r.cfn, a, b);
    let window: Vec<f64> = (0..r.t.len())
        .filter(|&i| r.t[i] >= a && r.t[i] <= b)
        .map(|i| r.cfn[i])
        .collect();
    let hi = window.iter().cloned().fold(f64::MIN, f64::max);
    let lo = window.iter().cloned().fold(f64::MAX, f64::min);
    eprintln!(
        "flat rail: mean CFN {mean:.1} N, min {lo:.1}, max {hi:.1}, ripple +-{:.2} %, energy error {:.3e}, wall {:.1} s",
        50.0 * (hi - lo) / LOAD,
        r.energy_error,
        r.wall
    );
    assert!(((mean - LOAD) / LOAD).abs() < 0.01, "mean {mean} vs {LOAD}");
    // The settled standing wheel carries the load too (end of step 1, after the ramp and
    // 20 ms of hold with the pad dashpots): within 1 %.
    let settled = mean_over(&r.t, &r.cfn, SETTLE - 0.012, SETTLE);
    assert!(((settled - LOAD) / LOAD).abs() < 0.01, "settled {settled}");
    // Energy balance within 1 % (issue 4).
    assert!(r.energy_error < 0.01, "energy error {}", r.energy_error);
}

#[test]
fn a_cosine_dip_gives_the_sharp_p1_then_the_broader_p2() {
    // Mandal's dip (000 Eq. 7): depth 1 mm, quarter wavelength 0.5 m (lambda_d = 2 m),
    // starting mid-span at x0 = 4.8 m: the joint (deepest point) at x0 + lambda_d / 4 = 5.3 m,
    // the dip ends at 5.8 m.
    let (depth, lambda, x0) = (1e-3, 2.0, 4.8);
    let r = run(
        "rolling_dip",
        Case::prescribed(V, 0.0, Some((depth, lambda, x0))),
    );
    let t_joint = time_at(x0 + 0.25 * lambda);
    let peak = |a: f64, b: f64| {
        (0..r.t.len())
            .filter(|&i| r.t[i] >= t_joint + a && r.t[i] <= t_joint + b)
            .map(|i| (r.cfn[i], r.t[i] - t_joint))
            .fold((f64::MIN, 0.0), |m, p| if p.0 > m.0 { p } else { m })
    };
    // 000 section 1.2: P1 is the high-frequency (200-1000 Hz) short peak immediately after
    // the impact at the joint (the kink of the dip, where the slope turns from -2 pi h /
    // lambda_d to +2 pi h / lambda_d); P2 the delayed, lower-frequency (50-200 Hz) peak, the
    // highest one after the high-frequency shocks have died out (Fig. 3 b). Windows: P1 in
    // the first 1 ms after the wheel centre passes the joint (half a period at 500 Hz), P2
    // from 1 ms to 8 ms (up to 0.7 of a period of the 86 Hz wheel-on-track mode).
    let (p1, t1) = peak(0.0, 1e-3);
    let (p2, t2) = peak(1e-3, 8e-3);
    let (before, _) = peak(-2e-3, -0.1e-3);
    eprintln!(
        "dip: before {before:.0} N, P1 {p1:.0} N at {:.3} ms, P2 {p2:.0} N at {:.3} ms, energy error {:.3e}, wall {:.1} s",
        1e3 * t1,
        1e3 * t2,
        r.energy_error,
        r.wall
    );
    // Both peaks are impact forces well above the static load: the wheel meets the
    // upward slope change 2 alpha = 4 pi h / lambda_d = 6.3 mrad at V, a vertical velocity
    // change of 2 alpha V = 0.21 m/s; Jenkins (000 Eq. 1) gives increments of tens of kN.
    // 10 % above the static load is a floor that a flat rail (ripple below 7 %) does not
    // reach.
    assert!(p1 > 1.1 * LOAD && p2 > 1.1 * LOAD, "P1 {p1}, P2 {p2}");
    // P1 is sharp: just before the joint the force is near the static load (the
    // first half of the dip only unloads by m V^2 h (2 pi / lambda_d)^2 = 5.5 kN).
    assert!(before < 1.1 * LOAD, "force before the joint {before}");
    assert!(t1 < t2);
    assert!(r.energy_error < 0.01, "energy error {}", r.energy_error);
}

#[test]
fn rolling_slowly_the_contact_force_is_the_static_load() {
    // At 2 m/s the sleeper-passing frequency V / 0.6 = 3.3 Hz and the element-passing one
    // V / 0.05 = 40 Hz (the rail top fibre is piecewise straight between nodes) are below
    // the 86 Hz wheel-on-track mode, so the wheel rides the deflection bowl quasi-statically
    // (accelerations m (2 pi 3.3)^2 x 1e-4 m ~ 0.05 % of the load). Away from the start
    // (the acceleration transient, damped by the pads), the contact force is the static
    // load 125 kN within 1 % at every increment (issue 4). At the source's 33.33 m/s the
    // same track is not quasi-static: the ripple is the track's response (see above).
    let v = 2.0;
    let case = Case {
        roll: 0.5 * ACCELERATE + 2.0 * SPACING / v + 0.3,
        ..Case::prescribed(v, 0.0, None)
    };
    let r = run("rolling_slow", case);
    let a = SETTLE + 0.5 * ACCELERATE + 0.3;
    let window: Vec<f64> = (0..r.t.len())
        .filter(|&i| r.t[i] >= a)
        .map(|i| r.cfn[i])
        .collect();
    let hi = window.iter().cloned().fold(f64::MIN, f64::max);
    let lo = window.iter().cloned().fold(f64::MAX, f64::min);
    eprintln!(
        "slow rolling: CFN from {lo:.1} to {hi:.1} N over {} samples, energy error {:.3e}, wall {:.1} s",
        window.len(),
        r.energy_error,
        r.wall
    );
    assert!(window.len() > 1000);
    assert!((hi - LOAD).abs() < 0.01 * LOAD && (lo - LOAD).abs() < 0.01 * LOAD);
    assert!(r.energy_error < 0.01, "energy error {}", r.energy_error);
}

/// ABAQUS's smooth step xi^3 (10 - 15 xi + 6 xi^2) and its derivative.
fn smooth(xi: f64) -> (f64, f64) {
    let x = xi.clamp(0.0, 1.0);
    (
        x * x * x * (10.0 - 15.0 * x + 6.0 * x * x),
        30.0 * x * x * (1.0 - x) * (1.0 - x),
    )
}

#[test]
fn a_wheel_free_to_roll_is_spun_up_by_friction() {
    // The wheel is driven forward to V = 10 m/s (smooth step over 20 ms) with its rotation
    // free and at rest, mu = 0.3. Rigid-body mechanics: once it slides, friction mu N
    // spins it up at R dw/dt = a = mu N R^2 / I = 150 m/s^2 until w R catches up with the
    // speed; from then on it rolls (spin V / R) and the friction force stays below mu N.
    // (Before sliding starts, the wheel's spin lags the drive: the tangential contact
    // spring and the rail's axial compliance, about 6e8 N/m in series against
    // I / R^2 = 250 kg, ring at ~250 Hz, as slowly as the 2 ms onset of the drive, so the
    // rigid-track time of the slip end is not a closed form here; the rate is.)
    let v = 10.0;
    let mu = 0.3;
    let case = Case {
        turning: Turning::FreeFromRest,
        roll: 0.1,
        ..Case::prescribed(v, mu, None)
    };
    let r = run("rolling_spin_up", case);
    let a = mu * LOAD * R * R / INERTIA;
    let step_t = |i: usize| r.t[i] - SETTLE;
    // Least-squares slope of w R over the sliding phase 10..50 ms.
    let sliding: Vec<usize> = (0..r.t.len())
        .filter(|&i| step_t(i) > 0.01 && step_t(i) < 0.05)
        .collect();
    let n = sliding.len() as f64;
    let (mt, mw) = sliding.iter().fold((0.0, 0.0), |(st, sw), &i| {
        (st + r.t[i] / n, sw - r.spin[i] * R / n)
    });
    let (mut sxy, mut sxx) = (0.0, 0.0);
    for &i in &sliding {
        sxy += (r.t[i] - mt) * (-r.spin[i] * R - mw);
        sxx += (r.t[i] - mt).powi(2);
    }
    let rate = sxy / sxx;
    let ratio = sliding.iter().map(|&i| r.cfs[i] / r.cfn[i]).sum::<f64>() / n;
    // The slip ends when the dissipation stops growing.
    let last = r.t.len() - 1;
    let slip_end = (0..r.t.len())
        .find(|&i| step_t(i) > 0.0 && r.allfd[last] - r.allfd[i] < 1e-6 * r.allfd[last])
        .unwrap();
    // The dissipation is the friction force's work on the slip, int CFS (v - |w| R) dt
    // (the rail point is still while the friction force is constant).
    let speed = |t: f64| v * smooth(t / ACCELERATE).0;
    let mut work = 0.0;
    for i in 1..=slip_end {
        if step_t(i - 1) >= 0.0 {
            let slip = |j: usize| speed(step_t(j)) + r.spin[j] * R;
            work += 0.5 * (r.cfs[i] * slip(i) + r.cfs[i - 1] * slip(i - 1)) * (r.t[i] - r.t[i - 1]);
        }
    }
    let fd = r.allfd[last] - r.allfd[r.t.iter().position(|&x| x >= SETTLE).unwrap()];
    let rolling: Vec<usize> = (slip_end + 1..r.t.len())
        .filter(|&i| r.t[i] > r.t[slip_end] + 0.005)
        .collect();
    let rolling_cfs = rolling.iter().map(|&i| r.cfs[i]).fold(0.0, f64::max);
    let spin = rolling.iter().map(|&i| r.spin[i]).sum::<f64>() / rolling.len() as f64;
    eprintln!(
        "spin-up: R dw/dt {rate:.2} m/s2 (closed form {a:.2}), CFS/CFN sliding {ratio:.4}, slip \
         ends at {:.4} s, ALLFD {fd:.1} J vs slip work {work:.1} J, rolling spin {spin:.3} \
         rad/s (V/R = {:.3}), largest CFS rolling {rolling_cfs:.0} N, energy error {:.2e}, \
         wall {:.1} s",
        step_t(slip_end),
        v / R,
        r.energy_error,
        r.wall
    );
    // While sliding the shear force is mu times the normal force (Coulomb), within 1 %.
    assert!((ratio - mu).abs() < 0.01 * mu, "CFS/CFN {ratio}");
    // Spin-up rate mu N R^2 / I within 1 % (N ripples by +-2 % about the load with the
    // pads; its mean is the load).
    assert!((rate - a).abs() < 0.01 * a, "R dw/dt {rate} vs {a}");
    // ALLFD is the friction force's work on the slip within 1 %.
    assert!((fd - work).abs() < 0.01 * work, "ALLFD {fd} vs {work}");
    // Then it rolls: mean spin V / R within 1 % (clockwise, negative about z), sticking:
    // the tangential force stays below the Coulomb limit. (It oscillates: the sudden
    // stick excites the undamped tangential penalty spring against the wheel's inertia.)
    assert!((spin + v / R).abs() < 0.01 * v / R, "spin {spin}");
    assert!(rolling_cfs < mu * LOAD, "CFS while rolling {rolling_cfs}");
    assert!(r.energy_error < 0.01, "energy error {}", r.energy_error);
}

#[test]
fn a_free_rolling_wheel_with_friction_keeps_rolling_at_speed() {
    // At V = 33.33 m/s the wheel is spun up with the drive (prescribed rotation -V/R),
    // then released: under friction 0.3 it must keep rolling (spin V/R within 1 %), the
    // tangential force staying below mu N (it sticks), while the mean contact force is
    // still the static load within 1 % (impulse balance).
    let case = Case {
        turning: Turning::FreeAfterSpinUp,
        ..Case::prescribed(V, 0.3, None)
    };
    let r = run("rolling_free_friction", case);
    let a = SETTLE + ROLL + 0.02;
    let idx: Vec<usize> = (0..r.t.len()).filter(|&i| r.t[i] >= a).collect();
    let max_cfs = idx.iter().map(|&i| r.cfs[i]).fold(0.0, f64::max);
    let (t0, t1) = (r.t[idx[0]], r.t[*idx.last().unwrap()]);
    let mean = mean_over(&r.t, &r.cfn, t0, t1);
    let spin = idx
        .iter()
        .map(|&i| r.spin[i])
        .fold(0.0, |m: f64, w| m.max((w + V / R).abs()));
    eprintln!(
        "free rolling with friction: mean CFN {mean:.0} N, max CFS {max_cfs:.0} N, \
         largest spin deviation {spin:.4} rad/s, energy error {:.2e}, wall {:.1} s",
        r.energy_error, r.wall
    );
    assert!(((mean - LOAD) / LOAD).abs() < 0.01, "mean {mean}");
    assert!(spin < 0.01 * V / R, "spin deviation {spin}");
    assert!(max_cfs < 0.3 * LOAD, "CFS {max_cfs}");
    assert!(r.energy_error < 0.01, "energy error {}", r.energy_error);
}
