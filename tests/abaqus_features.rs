//! The ABAQUS features issue 15 found missing in the engine, each against its closed form:
//! `*Equation` by elimination (explicit and `*Frequency`), the maximum increment of
//! `*Dynamic, Explicit`, a dashpot in the stable increment (the damped central-difference
//! limit) and mass-proportional damping, the loud energy-balance warning, hourglass
//! scaling by `*Section Controls`, a massless rigid body with prescribed motion, and what
//! `check` must refuse as `run` does.

mod common;

use common::{out_dir, run_deck, Table};
use railfe::deck::reader::read_str;
use railfe::run::{self as solver, RunOptions};
use std::f64::consts::PI;

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs()
}

/// Three point masses on x: node 2 (m1) on a spring k to the fixed node 1; node 3 (m2)
/// with u3 = 2 u2 (`3,1,1., 2,1,-2.`) and node 4 (m3) with u4 = u3 (a chain). The
/// constrained system has one dof q = u2 with the kinetic energy
/// (m1 + 4 m2 + 4 m3) q'^2 / 2 (Lagrange): omega^2 = k / (m1 + 4 m2 + 4 m3).
const M1: f64 = 2.0;
const M2: f64 = 0.5;
const M3: f64 = 0.25;
const K: f64 = 1.0e4;

fn chain(step: &str, initial: bool) -> String {
    let ic = if initial {
        "*Initial Conditions, type=VELOCITY\n2, 1, 0.1\n3, 1, 0.2\n4, 1, 0.2\n"
    } else {
        ""
    };
    format!(
        "*Node\n1, 0, 0, 0\n2, 1, 0, 0\n3, 2, 0, 0\n4, 3, 0, 0\n\
         *Element, type=SPRINGA, elset=S\n1, 1, 2\n\
         *Element, type=MASS, elset=MA\n2, 2\n*Element, type=MASS, elset=MB\n3, 3\n\
         *Element, type=MASS, elset=MC\n4, 4\n\
         *Spring, elset=S\n\n{K}\n*Mass, elset=MA\n{M1}\n*Mass, elset=MB\n{M2}\n*Mass, elset=MC\n{M3}\n\
         *Equation\n2\n3, 1, 1., 2, 1, -2.\n*Equation\n2\n4, 1, 1., 3, 1, -1.\n\
         *Boundary\n1, 1, 3\n2, 2, 3\n3, 2, 3\n4, 2, 3\n{ic}{step}"
    )
}

fn chain_omega() -> f64 {
    (K / (M1 + 4.0 * M2 + 4.0 * M3)).sqrt()
}

#[test]
fn equations_eliminate_dofs_in_an_explicit_step() {
    let omega = chain_omega();
    let period = 2.0 * PI / omega;
    let step = format!(
        "*Step\n*Dynamic, Explicit\n, {}, , {}\n*Output, history, frequency=1\n*Node Output, nset=N\nU1, V1\n*End Step\n",
        1.5 * period,
        period / 400.0
    );
    let deck = chain(&step, true).replace("*Node\n", "*Node, nset=N\n");
    let dir = out_dir("eq_chain");
    let out = run_deck(&deck, &dir, "chain", 1);
    assert!(out.aborted.is_none());
    let h = Table::read(&dir.join("history.csv"));
    let t = h.time();
    let (u2, u3, u4) = (h.column("U1:N2"), h.column("U1:N3"), h.column("U1:N4"));
    // The constraints hold to round-off at every output.
    for i in 0..t.len() {
        assert!(
            (u3[i] - 2.0 * u2[i]).abs() <= 1e-12 * u3[i].abs().max(1e-9),
            "{i}"
        );
        assert!(
            (u4[i] - u3[i]).abs() <= 1e-12 * u3[i].abs().max(1e-9),
            "{i}"
        );
    }
    // u2 = (v0 / omega) sin(omega t) with v0 = 0.1: amplitude and the half period from the
    // first zero crossing after the start. The increment is 0.9 x 2 / omega of the
    // spring on the lumped master mass (about 3.5 increments a period), so central
    // differences shorten the period by about (omega dt)^2 / 24 = 13 % and the sampled
    // amplitude misses the crest: the checks are the discrete solution's. A maximum
    // increment of period / 400 makes both 0.1 %-exact.
    let amplitude = u2.iter().fold(0.0f64, |a, &b| a.max(b.abs()));
    assert!(
        rel(amplitude, 0.1 / omega) < 1e-3,
        "{amplitude} vs {}",
        0.1 / omega
    );
    let crossings = common::zero_crossings(&t, &u2);
    let half = crossings
        .iter()
        .find(|&&c| c > 0.1 * period)
        .copied()
        .unwrap();
    assert!(rel(half, 0.5 * period) < 1e-3, "{half} vs {}", 0.5 * period);
    // Energy: the kinetic energy of the constrained motion is conserved with the spring's.
    assert!(
        out.summary.max_energy_error < 1e-3,
        "{}",
        out.summary.max_energy_error
    );
}

#[test]
fn equations_eliminate_dofs_in_a_frequency_step() {
    let step = "*Step, perturbation\n*Frequency\n1\n*End Step\n";
    let model = read_str(&chain(step, false), "chain_freq.inp").unwrap();
    let (engine, _) = railfe::engine::prepare(&model).unwrap();
    let modes = railfe::steps::frequency::extract(&engine, &model, &model.steps[0]).unwrap();
    // f = omega / 2 pi with the Lagrange mass m1 + 4 m2 + 4 m3 (exact: the lumping of a
    // one-term equation is exact, w^2 m); the solver's tolerance 1e-9.
    let f = chain_omega() / (2.0 * PI);
    assert!(
        rel(modes.frequencies[0], f) < 1e-9,
        "{:?} vs {f}",
        modes.frequencies
    );
}

#[test]
fn equations_the_engine_cannot_honour_are_refused_with_their_line() {
    // The eliminated dof is prescribed.
    let bad = chain("*Step\n*Dynamic, Explicit\n, 1e-3\n*End Step\n", false)
        .replace("*Boundary\n1, 1, 3\n", "*Boundary\n1, 1, 3\n3, 1, 1\n");
    let model = read_str(&bad, "bad.inp").unwrap();
    let e = railfe::engine::prepare(&model).err().unwrap();
    assert!(e.message.contains("also prescribed"), "{e}");
    assert_eq!(e.origin.line, 24, "{e}");
}

/// A 1 kg point mass on a spring k = 1e4 N/m (omega = 100 rad/s), with a dashpot c in
/// parallel, released from rest under a 100 N step load.
fn oscillator(c: f64, step_extra: &str, dynamic: &str) -> String {
    format!(
        "*Node, nset=ALL\n1, 0, 0, 0\n2, 1, 0, 0\n\
         *Element, type=SPRINGA, elset=S\n1, 1, 2\n*Element, type=DASHPOTA, elset=D\n2, 1, 2\n\
         *Element, type=MASS, elset=M\n3, 2\n\
         *Spring, elset=S\n\n1e4\n*Dashpot, elset=D\n\n{c}\n*Mass, elset=M\n1.\n\
         *Boundary\n1, 1, 3\n2, 2, 3\n\
         *Step\n{dynamic}\n*Cload\n2, 1, 100.\n{step_extra}\
         *Output, history, frequency=1\n*Node Output, nset=ALL\nU1\n*End Step\n"
    )
}

#[test]
fn a_dashpot_in_parallel_with_a_spring_sets_the_damped_limit() {
    // zeta = c / (2 sqrt(k m)) = 0.2: the central-difference limit with the damping force
    // from the lagged velocity is (2 / omega)(sqrt(1 + zeta^2) - zeta) (ABAQUS Analysis
    // User's Guide, "Explicit dynamic analysis"; the spectral radius of the update is 1
    // there, tested in element::connector). Before issue 15 the estimate was 2 / omega
    // and the run grew without bound at 0.9 of it.
    let (omega, zeta) = (100.0f64, 0.2f64);
    let c = 2.0 * zeta * omega;
    let coarse = oscillator(c, "", "*Dynamic, Explicit\n, 0.5");
    let model = read_str(&coarse, "osc.inp").unwrap();
    let plan = railfe::preflight::check(&model, 0.9, false).unwrap();
    let step = plan.steps[0].as_ref().unwrap();
    let limit = (2.0 / omega) * ((1.0 + zeta * zeta).sqrt() - zeta);
    assert!(
        rel(step.stable.dt, limit) < 1e-12,
        "{} vs {limit}",
        step.stable.dt
    );
    assert!(rel(step.dt, 0.9 * limit) < 1e-12);
    // At 0.9 of that limit (four increments a period) the run stays bounded and settles
    // to F / k = 0.01 m (exp(-zeta omega t) = 5e-5 after 0.5 s: 1 %).
    let dir = out_dir("dashpot_coarse");
    let out = run_deck(&coarse, &dir, "osc", 1);
    assert!(out.aborted.is_none());
    let u = Table::read(&dir.join("history.csv")).column("U1:N2");
    assert!(
        rel(*u.last().unwrap(), 0.01) < 0.01,
        "{}",
        u.last().unwrap()
    );
    assert!(u.iter().all(|x| x.abs() < 0.02), "{u:?}");
    // Resolved (maximum increment 2e-4 s, 160 increments a half period): the first peak
    // (F / k)(1 + exp(-zeta pi / sqrt(1 - zeta^2))) at the damped half period
    // pi / (omega sqrt(1 - zeta^2)) (Clough and Penzien, Dynamics of Structures, step
    // load on a damped SDOF). 0.5 % on both: at omega dt = 0.02 the lagged-velocity
    // damping errs by O(omega dt) of the damping's own effect and the sampling by
    // (omega dt)^2 / 2 of the peak, both below 0.5 %.
    let fine = oscillator(c, "", "*Dynamic, Explicit\n, 0.1, , 2e-4");
    let dir = out_dir("dashpot_fine");
    let out = run_deck(&fine, &dir, "osc", 1);
    let h = Table::read(&dir.join("history.csv"));
    let (t, u) = (h.time(), h.column("U1:N2"));
    let i = (1..u.len() - 1)
        .find(|&i| u[i] >= u[i - 1] && u[i] > u[i + 1])
        .unwrap();
    let peak = 0.01 * (1.0 + (-zeta * PI / (1.0 - zeta * zeta).sqrt()).exp());
    let at = PI / (omega * (1.0 - zeta * zeta).sqrt());
    assert!(rel(u[i], peak) < 5e-3, "peak {} vs {peak}", u[i]);
    assert!(rel(t[i], at) < 5e-3, "at {} vs {at}", t[i]);
    assert!(
        out.summary.max_energy_error < 0.01,
        "{}",
        out.summary.max_energy_error
    );
}

#[test]
fn mass_proportional_damping_reduces_the_increment() {
    // *Global Damping alpha on the undamped oscillator: zeta = alpha / (2 omega) in its
    // (only) mode, limit (2 / omega)(sqrt(1 + zeta^2) - zeta); alpha = 40: zeta = 0.2.
    let omega = 100.0f64;
    let deck = oscillator(
        0.0,
        "*Global Damping, alpha=40.\n",
        "*Dynamic, Explicit\n, 0.1",
    );
    let model = read_str(&deck, "alpha.inp").unwrap();
    let plan = railfe::preflight::check(&model, 0.9, false).unwrap();
    let dt = plan.steps[0].as_ref().unwrap().stable.dt;
    let limit = (2.0 / omega) * (1.04f64.sqrt() - 0.2);
    assert!(rel(dt, limit) < 1e-12, "{dt} vs {limit}");
    assert_eq!(railfe::engine::time_increment::damped(1.0, 0.0), 1.0);
}

#[test]
fn an_energy_error_over_ten_percent_is_said_loudly() {
    // The fixed increment 0.9 x 2 / omega is above the damped limit (0.82 x 2 / omega at
    // zeta = 0.2): with --allow-unstable-increment the run grows, and it must say so.
    let deck = oscillator(
        40.0,
        "",
        "*Dynamic, Explicit, direct user control\n0.018, 1.",
    );
    let dir = out_dir("energy_loud");
    let path = dir.join("loud.inp");
    std::fs::write(&path, &deck).unwrap();
    let model = railfe::deck::read(&path).unwrap();
    let mut opts = RunOptions::new(dir.clone(), "loud");
    opts.quiet = true;
    opts.threads = 1;
    // Refused without the option: the fixed increment is above the stable estimate.
    assert!(solver::run(model.clone(), &opts).is_err());
    opts.allow_unstable_increment = true;
    let out = solver::run(model, &opts).unwrap();
    let msg = std::fs::read_to_string(dir.join("loud.msg")).unwrap();
    assert!(msg.contains("ENERGY BALANCE ERROR"), "{msg}");
    let printed = railfe::output::summary::print_summary(&out.summary);
    assert!(
        out.aborted.is_some() || printed.contains("WARNING   the energy balance error"),
        "{printed}"
    );
}

#[test]
fn the_maximum_increment_caps_the_automatic_one() {
    // Field 4 of the data line: at most 1e-4 s, below the spring's 0.9 x 2 / omega
    // = 0.018 s: 0.01 s / 1e-4 s = 100 increments exactly.
    let deck = oscillator(0.0, "", "*Dynamic, Explicit\n, 0.01, , 1e-4");
    let model = read_str(&deck, "max.inp").unwrap();
    let plan = railfe::preflight::check(&model, 0.9, false).unwrap();
    assert_eq!(plan.steps[0].as_ref().unwrap().dt, 1e-4);
    let dir = out_dir("max_increment");
    let out = run_deck(&deck, &dir, "maxinc", 1);
    assert!(
        (out.summary.increments as i64 - 100).abs() <= 1,
        "{}",
        out.summary.increments
    );
    assert!(out.summary.dt_max <= 1e-4 * (1.0 + 1e-12));
}

/// One C3D8R unit cube (steel), every node prescribed: u_x = c Gamma_a, the hourglass
/// pattern (+1, -1, +1, -1, +1, -1, +1, -1) over the nodes, ramped by a smooth step, the
/// other dofs fixed.
fn hourglass_cube(scale: Option<f64>) -> String {
    let grid = common::hex_grid("C3D8R", [1, 1, 1], [1.0, 1.0, 1.0]);
    let controls = match scale {
        Some(s) => format!("*Section Controls, name=HG, hourglass=STIFFNESS\n{s}\n"),
        None => String::new(),
    };
    let section = match scale {
        Some(_) => "*Solid Section, elset=ALL, material=STEEL, controls=HG\n",
        None => "*Solid Section, elset=ALL, material=STEEL\n",
    };
    let mut bc = String::from("*Nset, nset=NALL, generate\n1, 8, 1\n*Boundary\nNALL, 2, 3\n*Amplitude, name=RAMP, definition=SMOOTH STEP\n0, 0, 1e-4, 1\n*Step\n*Dynamic, Explicit\n, 1e-4\n*Boundary, amplitude=RAMP\n");
    for (n, sign) in hex_node_signs() {
        bc += &format!("{n}, 1, 1, {}\n", 1e-4 * sign);
    }
    bc += "*End Step\n";
    format!("{grid}{controls}{section}{}{bc}", common::STEEL)
}

/// The node labels of the unit cube grid with the sign of the hourglass pattern
/// Gamma = s(x) s(y) s(z) (s = -1 at 0, +1 at 1), which is orthogonal to the linear
/// fields on a cube: a pure hourglass mode, no uniform strain.
fn hex_node_signs() -> Vec<(u64, f64)> {
    let grid = common::hex_grid("C3D8R", [1, 1, 1], [1.0, 1.0, 1.0]);
    let mut out = Vec::new();
    let mut in_nodes = false;
    for line in grid.lines() {
        if line.to_ascii_uppercase().starts_with("*NODE") {
            in_nodes = true;
            continue;
        }
        if line.starts_with('*') {
            in_nodes = false;
        }
        if in_nodes {
            let f: Vec<f64> = line.split(',').map(|x| x.trim().parse().unwrap()).collect();
            let s = |x: f64| if x > 0.5 { 1.0 } else { -1.0 };
            out.push((f[0] as u64, s(f[1]) * s(f[2]) * s(f[3])));
        }
    }
    assert_eq!(out.len(), 8);
    out
}

#[test]
fn section_controls_scale_the_hourglass_stiffness() {
    // The hourglass energy of the mode u = c Gamma is (1/2) k q^2 with q = Gamma . u = 8 c
    // (element::hex8: k = 0.1 (M + G) V sum|grad|^2 / 72, V sum|grad|^2 = 1.5 on the unit
    // cube), times the *Section Controls scale factor; no strain energy (the mode is
    // orthogonal to the uniform strains). Round-off only: 1e-9.
    let (e, nu) = (2.1e11f64, 0.3f64);
    let g = e / (2.0 * (1.0 + nu));
    let lambda = e * nu / ((1.0 + nu) * (1.0 - 2.0 * nu));
    let k = 0.1 * (lambda + 2.0 * g + g) * 1.5 / 72.0;
    let c = 1e-4;
    for (scale, job) in [(None, "hg1"), (Some(0.25), "hg025"), (Some(2.0), "hg2")] {
        let dir = out_dir(&format!("hourglass_{job}"));
        let out = run_deck(&hourglass_cube(scale), &dir, job, 1);
        let h = Table::read(&dir.join("energy.csv"));
        let allae = *h.column("ALLAE").last().unwrap();
        let allse = *h.column("ALLSE").last().unwrap();
        let expect = 32.0 * k * c * c * scale.unwrap_or(1.0);
        assert!(
            rel(allae, expect) < 1e-9,
            "{job}: ALLAE {allae} vs {expect}"
        );
        assert!(allse.abs() < 1e-9 * expect, "{job}: ALLSE {allse}");
        assert!(out.aborted.is_none());
    }
}

#[test]
fn a_massless_rigid_body_moves_as_prescribed() {
    // An R3D4 body without mass: ABAQUS/Explicit runs it when its reference node has every
    // dof prescribed. u = v t exactly (a constant prescribed velocity).
    let body = "*Node, nset=ALL\n1, 0, 0, 0\n2, 1, 0, 0\n3, 1, 1, 0\n4, 0, 1, 0\n10, 0.5, 0.5, 0\n\
                11, 3, 0, 0\n12, 4, 0, 0\n\
                *Element, type=R3D4, elset=PLATE\n1, 1, 2, 3, 4\n\
                *Rigid Body, ref node=10, elset=PLATE\n\
                *Element, type=SPRINGA, elset=S\n2, 11, 12\n*Element, type=MASS, elset=M\n3, 12\n\
                *Spring, elset=S\n\n1e4\n*Mass, elset=M\n1.\n*Boundary\n11, 1, 3\n12, 2, 3\n";
    let step =
        "*Step\n*Dynamic, Explicit\n, 0.01\n*Boundary, type=VELOCITY\n10, 1, 1, 2.\n10, 2, 6, 0.\n\
                *Output, history, frequency=1\n*Node Output, nset=ALL\nU1\n*End Step\n";
    let dir = out_dir("massless_rigid");
    let out = run_deck(&format!("{body}{step}"), &dir, "massless", 1);
    assert!(out.aborted.is_none());
    let h = Table::read(&dir.join("history.csv"));
    let (t, u) = (h.time(), h.column("U1:N3"));
    let (tl, ul) = (*t.last().unwrap(), *u.last().unwrap());
    assert!(rel(ul, 2.0 * tl) < 1e-9, "{ul} vs {}", 2.0 * tl);
    // Without the rotations prescribed, the body cannot be integrated: refused with the
    // *Rigid Body line.
    let partial = step.replace("10, 2, 6, 0.", "10, 2, 3, 0.");
    let model = read_str(&format!("{body}{partial}"), "partial.inp").unwrap();
    let e = railfe::engine::prepare(&model).err().unwrap();
    assert!(e.message.contains("has no mass"), "{e}");
    assert_eq!(e.origin.line, 11, "{e}");
}

#[test]
fn check_refuses_what_run_refuses() {
    let check = |deck: &str| {
        let model = read_str(deck, "c.inp").unwrap();
        railfe::preflight::check(&model, 0.9, false)
            .err()
            .map(|e| e.to_string())
            .unwrap_or_default()
    };
    // An R3D4 outside any *Rigid Body: no mass, nothing moves it.
    let loose = "*Node\n1, 0, 0, 0\n2, 1, 0, 0\n3, 1, 1, 0\n4, 0, 1, 0\n5, 3, 0, 0\n6, 4, 0, 0\n\
                 *Element, type=R3D4, elset=PLATE\n1, 1, 2, 3, 4\n\
                 *Element, type=SPRINGA, elset=S\n2, 5, 6\n*Element, type=MASS, elset=M\n3, 6\n\
                 *Spring, elset=S\n\n1e4\n*Mass, elset=M\n1.\n*Boundary\n5, 1, 3\n\
                 *Step\n*Dynamic, Explicit\n, 0.01\n*End Step\n";
    let e = check(loose);
    assert!(
        e.contains("c.inp:9") && e.contains("outside any *Rigid Body"),
        "{e}"
    );
    // A boundary condition on a rigid body's member node.
    let member = "*Node\n1, 0, 0, 0\n2, 1, 0, 0\n3, 1, 1, 0\n4, 0, 1, 0\n10, 0.5, 0.5, 0\n20, 2, 2, 0\n\
                  *Element, type=R3D4, elset=PLATE\n1, 1, 2, 3, 4\n*Element, type=MASS, elset=M\n2, 10\n\
                  *Mass, elset=M\n1.\n*Rigid Body, ref node=10, elset=PLATE\n\
                  *Element, type=SPRINGA, elset=S\n3, 10, 20\n*Spring, elset=S\n\n1e4\n*Boundary\n20, 1, 3\n\
                  *Step\n*Dynamic, Explicit\n, 0.01\n*Boundary\n2, 1, 1\n*End Step\n";
    let e = check(member);
    assert!(e.contains("a node of a rigid body"), "{e}");
    // Nothing limits the increment: a point mass alone.
    let lone = "*Node\n1, 0, 0, 0\n*Element, type=MASS, elset=M\n1, 1\n*Mass, elset=M\n1.\n\
                *Step\n*Dynamic, Explicit\n, 0.01\n*End Step\n";
    let e = check(lone);
    assert!(
        e.contains("no element limits the stable time increment"),
        "{e}"
    );
}

#[test]
fn no_pvd_is_named_without_field_output() {
    let deck = oscillator(0.0, "", "*Dynamic, Explicit\n, 0.001");
    let dir = out_dir("no_field");
    let out = run_deck(&deck, &dir, "nofield", 1);
    assert!(out.summary.files.pvd.is_none());
    let printed = railfe::output::summary::print_summary(&out.summary);
    assert!(
        !printed.contains(".pvd") && !printed.contains("ParaView"),
        "{printed}"
    );
}

#[test]
fn frames_of_instances_tell_repeated_node_labels_apart() {
    // Two instances of one part: NODE_ID repeats 1, 2 in each; the point array PART says
    // which instance (part id 0 and 1, the cell PART's ids, named in PART_NAMES).
    let deck = "*Part, name=P\n*Node\n1, 0, 0, 0\n2, 1, 0, 0\n\
                *Element, type=SPRINGA, elset=S\n1, 1, 2\n*Element, type=MASS, elset=M\n2, 2\n\
                *Spring, elset=S\n\n1e4\n*Mass, elset=M\n1.\n*End Part\n\
                *Assembly, name=A\n*Instance, name=LEFT, part=P\n*End Instance\n\
                *Instance, name=RIGHT, part=P\n0, 2, 0\n*End Instance\n\
                *Nset, nset=FIX\nLEFT.1, RIGHT.1\n*End Assembly\n*Boundary\nFIX, 1, 3\n\
                *Step\n*Dynamic, Explicit\n, 0.001\n*Output, field, number interval=1\n\
                *Node Output\nU\n*End Step\n";
    let dir = out_dir("instance_points");
    run_deck(deck, &dir, "inst", 1);
    let vtu = std::fs::read_to_string(dir.join("inst_00000.vtu")).unwrap();
    let point_data = &vtu[vtu.find("<PointData").unwrap()..vtu.find("</PointData>").unwrap()];
    assert!(point_data.contains("Name=\"NODE_ID\""), "{point_data}");
    // The arrays are compressed binary: their headers carry the ranges. NODE_ID spans
    // 1..2 (labels repeat across the two instances), PART spans both instances' ids.
    assert!(
        point_data.contains("Name=\"NODE_ID\" format=\"binary\" RangeMin=\"1\" RangeMax=\"2\""),
        "{point_data}"
    );
    assert!(
        point_data.contains(
            "type=\"Int32\" Name=\"PART\" format=\"binary\" RangeMin=\"0\" RangeMax=\"1\""
        ),
        "{point_data}"
    );
}
