//! The 2D jointed-rail generator (issue 5): its parameter file, its validation, and the
//! deck it writes, read and prepared by railfe's own reader and engine, and run briefly.

mod common;
use common::*;
use railfe::mesh::jointed_rail_2d::{defaults_toml, write_deck, JointSupport, JointedRail2dParams};
use railfe::model::Model;

fn read(p: &JointedRail2dParams) -> Model {
    p.validate().unwrap();
    railfe::deck::reader::read_str(&write_deck(p), "jointed_rail_2d.inp")
        .unwrap_or_else(|e| panic!("generated deck rejected: {e}"))
}

fn members(m: &Model, set: &str, nodes: bool) -> Vec<usize> {
    let sets = if nodes { &m.nsets } else { &m.elsets };
    sets.get(set)
        .unwrap_or_else(|| panic!("no set {set}"))
        .members
        .clone()
}

/// Hand area of the source I section (section.rs test: flanges and clear web).
const RAIL_AREA: f64 = 0.146 * 0.028 + 0.0165 * 0.093 + 0.07 * 0.049;

#[test]
fn defaults_round_trip_through_toml() {
    let text = defaults_toml();
    let p = JointedRail2dParams::from_toml(&text, "defaults.toml").unwrap();
    assert_eq!(p, JointedRail2dParams::default());
    // Every key is optional: an empty file is the thesis model.
    assert_eq!(
        JointedRail2dParams::from_toml("", "empty.toml").unwrap(),
        JointedRail2dParams::default()
    );
    // One changed value keeps the others.
    let p = JointedRail2dParams::from_toml(
        "pad_stiffness = 5e8\njoint_support = \"supported\"\n",
        "x.toml",
    )
    .unwrap();
    assert_eq!(p.pad_stiffness, 5e8);
    assert_eq!(p.joint_support, JointSupport::Supported);
    assert_eq!(p.speed, 33.33);
    // The shipped parameter file is the defaults.
    let shipped = std::fs::read_to_string(
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("inputs/jointed_rail_2d.toml"),
    )
    .unwrap();
    assert_eq!(
        JointedRail2dParams::from_toml(&shipped, "inputs/jointed_rail_2d.toml").unwrap(),
        JointedRail2dParams::default()
    );
}

#[test]
fn an_unknown_key_is_an_error_with_file_and_line() {
    let e = JointedRail2dParams::from_toml("speed = 20.0\nwheel_radiuss = 0.4\n", "p.toml")
        .unwrap_err();
    let msg = e.to_string();
    assert!(msg.starts_with("p.toml:2"), "{msg}");
    assert!(msg.contains("wheel_radiuss"), "{msg}");
    // A wrong type too.
    let e = JointedRail2dParams::from_toml("wheels = \"two\"\n", "p.toml").unwrap_err();
    assert!(e.to_string().starts_with("p.toml:1"), "{e}");
}

#[test]
fn invalid_values_are_rejected() {
    let cases = [
        ("wheels = 4", "wheels"),
        ("wheels = 0", "wheels"),
        ("joint_gap = -0.01", "joint_gap"),
        ("joint_x = 0.2", "joint_x"),
        ("joint_x = 23.9", "joint_x"),
        ("rail_element = 0.0", "rail_element"),
        ("joint_bar_bolts = 3", "joint_bar_bolts"),
        ("joint_bar_length = 0.01", "joint_bar_length"),
        ("run_time = 0.715", "run_time"),
        ("start_x = 0.1", "start_x"),
        ("friction = -0.1", "friction"),
        (
            "ballast_flow_stress_ratio = 0.5",
            "ballast_flow_stress_ratio",
        ),
        ("sleeper_width = 0.6", "sleeper_width"),
    ];
    for (line, key) in cases {
        let text = format!("speed = 33.33\n{line}\n");
        let e = JointedRail2dParams::from_toml(&text, "bad.toml")
            .expect_err(&format!("{line} was accepted"));
        let msg = e.to_string();
        assert!(msg.contains(key), "{line}: {msg}");
        // The error points at the offending line.
        assert!(msg.starts_with("bad.toml:2"), "{line}: {msg}");
    }
    // Three wheels starting at the default place would put the last one off the track's start.
    let p = JointedRail2dParams {
        wheels: 3,
        start_x: 3.0,
        ..Default::default()
    };
    assert!(p.validate().unwrap_err().starts_with("start_x"));
}

#[test]
fn the_default_deck_reads_and_prepares_with_the_thesis_quantities() {
    let p = JointedRail2dParams::default();
    let m = read(&p);
    // Sleepers: suspended joint, 0.5 m pitch over 24 m: 0.25 ... 23.75, 48 sleepers of
    // 4 elements (5 nodes) each.
    let centres = members(&m, "SLEEPER-CENTRES", true);
    assert_eq!(centres.len(), 48);
    assert_eq!(members(&m, "SLEEPERS", false).len(), 48 * 4);
    assert_eq!(members(&m, "SLEEPERS", true).len(), 48 * 5);
    // Pads: one spring and one dashpot per sleeper.
    assert_eq!(members(&m, "PADS", false).len(), 2 * 48);
    // Joint bar: 0.6 m long, centred on the joint.
    let bar = members(&m, "JOINTBAR", false);
    let xs: Vec<f64> = bar
        .iter()
        .flat_map(|&e| m.elements[e].nodes.iter().map(|&n| m.nodes[n].x[0]))
        .collect();
    let (lo, hi) = xs
        .iter()
        .fold((f64::MAX, f64::MIN), |(a, b), &x| (a.min(x), b.max(x)));
    assert!((hi - lo - 0.6).abs() < 1e-12 && (0.5 * (hi + lo) - 12.0).abs() < 1e-12);
    assert_eq!(m.mpcs.len(), 4);
    // Rails: 2 x (12 - 0.005) m, no element longer than 0.05 m.
    let left = members(&m, "RAIL-LEFT", false);
    let right = members(&m, "RAIL-RIGHT", false);
    assert_eq!(left.len(), right.len());
    for &e in left.iter().chain(&right) {
        let [a, b] = [m.elements[e].nodes[0], m.elements[e].nodes[1]];
        assert!(m.nodes[b].x[0] - m.nodes[a].x[0] <= 0.05 + 1e-12);
    }
    // Ballast: 24 m x 0.3 m in 0.05 m squares.
    assert_eq!(members(&m, "BALLAST", false).len(), 480 * 6);
    assert_eq!(members(&m, "BALLAST-TOP", true).len(), 481);
    assert_eq!(members(&m, "WHEEL", true).len(), 1);

    let (engine, _) = railfe::engine::prepare(&m).unwrap_or_else(|e| panic!("{e}"));
    // Rail mass per metre: A rho = 0.0090525 x 7800 = 70.61 kg/m, from the lumped nodal
    // masses of the rail nodes, within 0.5 % (issue 5; lumping conserves mass, so the
    // agreement should be round-off). The bolted rail nodes' mass goes to the rigid link
    // they form with the bar, so they are left out: each carries half of its two elements,
    // A rho (h_left + h_right) / 2, taken off the rail length.
    let bar_mass = 7800.0 * 0.034 * 0.087 * 0.6;
    let bolted = members(&m, "BOLTS", true);
    let mut rail_mass = 0.0;
    let mut length = 0.0;
    for rail in ["RAIL-LEFT", "RAIL-RIGHT"] {
        let mut xs: Vec<(f64, usize)> = members(&m, rail, true)
            .into_iter()
            .map(|n| (m.nodes[n].x[0], n))
            .collect();
        xs.sort_by(|a, b| a.0.total_cmp(&b.0));
        length += xs[xs.len() - 1].0 - xs[0].0;
        for (i, &(_, n)) in xs.iter().enumerate() {
            if bolted.contains(&n) {
                length -= 0.5 * (xs[i + 1].0 - xs[i - 1].0);
            } else {
                rail_mass += engine.mass[n];
            }
        }
    }
    let per_metre = rail_mass / length;
    let expected = RAIL_AREA * 7800.0;
    eprintln!("rail mass {per_metre:.4} kg/m vs A rho {expected:.4} kg/m");
    assert!((per_metre / expected - 1.0).abs() < 0.005);
    // Total mass: rails, one 0.6 m bar 0.034 x 0.087, 48 half sleepers 1.3 x 0.18 x 0.26,
    // ballast 24 x 0.3 x 1 m, a 500 kg wheel and the 62 t bogie: the sum by hand, within
    // 1e-9 (lumping conserves mass).
    let total = expected * 23.99
        + bar_mass
        + 48.0 * 2500.0 * 1.3 * 0.18 * 0.26
        + 1600.0 * 24.0 * 0.3
        + 500.0
        + 62000.0;
    eprintln!("total mass {:.3} kg vs {total:.3} kg", engine.total_mass());
    assert!((engine.total_mass() / total - 1.0).abs() < 1e-9);
}

#[test]
fn suspended_and_supported_joints_sit_between_and_over_sleepers() {
    for (support, count) in [(JointSupport::Suspended, 48), (JointSupport::Supported, 49)] {
        let p = JointedRail2dParams {
            joint_support: support,
            ..Default::default()
        };
        let m = read(&p);
        let xs: Vec<f64> = members(&m, "SLEEPER-CENTRES", true)
            .iter()
            .map(|&n| m.nodes[n].x[0])
            .collect();
        assert_eq!(xs.len(), count);
        let nearest = xs
            .iter()
            .map(|x| (x - p.joint_x).abs())
            .fold(f64::MAX, f64::min);
        match support {
            // Half a pitch either side of the joint.
            JointSupport::Suspended => assert!((nearest - 0.25).abs() < 1e-12),
            // A sleeper under the gap, carrying a half pad under each rail end.
            JointSupport::Supported => {
                assert!(nearest < 1e-12);
                assert_eq!(members(&m, "PAD-SPRINGS-HALF", false).len(), 2);
                assert_eq!(members(&m, "PADS", false).len(), 2 * 48 + 4);
            }
        }
        railfe::engine::prepare(&m).unwrap_or_else(|e| panic!("{e}"));
    }
}

#[test]
fn several_wheels_and_a_dip_read_and_prepare() {
    let p = JointedRail2dParams {
        wheels: 3,
        start_x: 6.0,
        dip_depth: 1e-3,
        contact: railfe::mesh::jointed_rail_2d::ContactLaw::Hard,
        ..Default::default()
    };
    let m = read(&p);
    assert_eq!(members(&m, "WHEEL", true).len(), 3);
    assert_eq!(m.contact_pairs.len(), 3 + 1);
    assert_eq!(m.irregularities.len(), 1);
    railfe::engine::prepare(&m).unwrap_or_else(|e| panic!("{e}"));
}

/// A 2 x 3 m track, the wheel 1 m ahead of the joint, settled and then rolled for 20 ms.
#[test]
fn a_short_run_settles_to_the_static_load_and_balances_energy() {
    let p = JointedRail2dParams {
        track_length: 6.0,
        joint_x: 3.0,
        start_x: 2.0,
        settle_time: 0.08,
        settle_ramp: 0.04,
        run_time: 0.02,
        accelerate_time: 0.01,
        history_interval: 1e-4,
        field_interval: 0.05,
        ..Default::default()
    };
    p.validate().unwrap();
    let dir = out_dir("mesh_jointed_rail_2d_short");
    let start = std::time::Instant::now();
    let out = run_deck(&write_deck(&p), &dir, "short", 2);
    let wall = start.elapsed().as_secs_f64();
    assert!(out.aborted.is_none(), "{:?}", out.aborted);
    let h = Table::read(&dir.join("history.csv"));
    let t = h.time();
    let cfn = h.column("CFN:WHEEL-RAIL");
    // The standing wheel at rest: vertical equilibrium of the wheel (no gravity) gives
    // CFN = P - k_s (u2_bogie - u2_wheel): the load less what the suspension spring takes
    // as the wheel sinks under the 62 t bogie, which barely moves in 80 ms (its bounce on
    // the suspension is 0.87 Hz). Means over the last 20 ms of the settling step (after the
    // 40 ms ramp), within 1 % of P: what is left of the wheel-on-track vibration after the
    // pad dashpots' damping.
    let col = |prefix: &str, set: &str| {
        let m = railfe::deck::reader::read_str(&write_deck(&p), "x.inp").unwrap();
        let n = m.nsets[set].members[0];
        h.column(&format!("{prefix}:{}", m.node_name(n)))
    };
    let (uw, ub) = (col("U2", "WHEEL"), col("U2", "BOGIE"));
    let window: Vec<usize> = (0..t.len())
        .filter(|&i| t[i] > p.settle_time - 0.02 && t[i] <= p.settle_time)
        .collect();
    let mean = |y: &[f64]| window.iter().map(|&i| y[i]).sum::<f64>() / window.len() as f64;
    let cfn_mean = mean(&cfn);
    let expected = p.wheel_load - p.suspension_stiffness * (mean(&ub) - mean(&uw));
    eprintln!(
        "settled CFN {cfn_mean:.1} N, P - k_s (u_b - u_w) = {expected:.1} N (load {} N), energy error {:.3e}, increments {}, wall {wall:.1} s",
        p.wheel_load, out.summary.max_energy_error, out.summary.increments
    );
    assert!((cfn_mean - expected).abs() < 0.01 * p.wheel_load);
    // The suspension share stays small: the contact force is the load within 3 %.
    assert!((cfn_mean / p.wheel_load - 1.0).abs() < 0.03);
    // Energy balance within 1 % (issue 5).
    assert!(out.summary.max_energy_error < 0.01);
    // The wheel rolled: its x moved by about V (run - accelerate/2) = 0.5 m.
    let u1 = h.column(
        &h.header
            .iter()
            .find(|c| c.starts_with("U1:"))
            .unwrap()
            .clone(),
    );
    let moved = u1[u1.len() - 1];
    assert!((moved - p.speed * 0.015).abs() < 0.01, "moved {moved}");
    // The joint bar carries stress once the wheel load is on.
    let mises = h.column("MISES:max(JOINTBAR)");
    assert!(mises[mises.len() - 1] > 0.0);
}

/// Rail nodes (both rails) within the joint bar's span, as (x, node).
fn rail_nodes_on_bar(m: &Model, p: &JointedRail2dParams) -> Vec<(f64, usize)> {
    ["RAIL-LEFT", "RAIL-RIGHT"]
        .iter()
        .flat_map(|s| members(m, s, true))
        .map(|n| (m.nodes[n].x[0], n))
        .filter(|(x, _)| (x - p.joint_x).abs() <= 0.5 * p.joint_bar_length + 1e-9)
        .collect()
}

fn distance(m: &Model, a: usize, b: usize) -> f64 {
    let (x, y) = (m.nodes[a].x, m.nodes[b].x);
    ((x[0] - y[0]).powi(2) + (x[1] - y[1]).powi(2)).sqrt()
}

#[test]
fn joint_bar_options_build_what_their_docs_say() {
    use railfe::mesh::jointed_rail_2d::JointBarConnection;
    let base = JointedRail2dParams::default();
    let m0 = read(&base);
    let (e0, _) = railfe::engine::prepare(&m0).unwrap();
    // Bolts (default): four rigid links between coincident rail and bar nodes at
    // +-0.075, +-0.225 m.
    assert_eq!(m0.mpcs.len(), 4);
    assert!(m0
        .mpcs
        .iter()
        .all(|l| distance(&m0, l.slave, l.master) < 1e-12));

    // Tied: a link at every rail node along the bar, each to a coincident bar node.
    let tied = JointedRail2dParams {
        joint_bar_connection: JointBarConnection::Tied,
        ..Default::default()
    };
    let m = read(&tied);
    let on_bar = rail_nodes_on_bar(&m, &tied);
    assert!(on_bar.len() > 4);
    assert_eq!(m.mpcs.len(), on_bar.len());
    assert!(m
        .mpcs
        .iter()
        .all(|l| distance(&m, l.slave, l.master) < 1e-12));
    railfe::engine::prepare(&m).unwrap_or_else(|e| panic!("{e}"));

    // Pinned: no rigid link; one *Tie of the four bolted rail nodes to the bar's line.
    let pinned = JointedRail2dParams {
        joint_bar_connection: JointBarConnection::Pinned,
        ..Default::default()
    };
    let m = read(&pinned);
    assert!(m.mpcs.is_empty());
    assert_eq!(m.ties.len(), 1);
    assert_eq!(members(&m, "BOLTS", true).len(), 4);
    railfe::engine::prepare(&m).unwrap_or_else(|e| panic!("{e}"));

    // Rail ends joined: a fifth link across the gap, as long as the gap.
    let joined = JointedRail2dParams {
        rail_ends_joined: true,
        ..Default::default()
    };
    let m = read(&joined);
    assert_eq!(m.mpcs.len(), 5);
    let l = &m.mpcs[4];
    assert!((distance(&m, l.slave, l.master) - joined.joint_gap).abs() < 1e-12);
    railfe::engine::prepare(&m).unwrap_or_else(|e| panic!("{e}"));

    // Rail rotation held: dof 6 of every rail node, the bolted ones through their masters
    // (the bar nodes they are rigidly linked to): rail nodes - 4 + 4.
    let held = JointedRail2dParams {
        rail_rotation_held: true,
        ..Default::default()
    };
    let m = read(&held);
    let rails = members(&m, "RAIL-LEFT", true).len() + members(&m, "RAIL-RIGHT", true).len();
    let rotation = members(&m, "RAIL-ROTATION", true);
    assert_eq!(rotation.len(), rails);
    assert!(m
        .boundaries
        .iter()
        .any(|b| b.nodes == rotation && b.first_dof == 6 && b.last_dof == 6));
    railfe::engine::prepare(&m).unwrap_or_else(|e| panic!("{e}"));

    // Two bars: the section doubles out of plane, so the lumped mass grows by one bar,
    // rho a b L = 7800 x 0.034 x 0.087 x 0.6 (lumping conserves mass: round-off, 1e-9).
    let two = JointedRail2dParams {
        joint_bars: 2,
        ..Default::default()
    };
    let m = read(&two);
    let (e2, _) = railfe::engine::prepare(&m).unwrap();
    let one_bar = 7800.0 * 0.034 * 0.087 * 0.6;
    assert!((e2.total_mass() - e0.total_mass() - one_bar).abs() < 1e-9 * e0.total_mass());

    // Offset: the bar's nodes 74 mm below the rail's, linked by eccentric rigid links of
    // that length.
    let offset = JointedRail2dParams {
        joint_bar_offset: -0.074,
        ..Default::default()
    };
    let m = read(&offset);
    assert_eq!(m.mpcs.len(), 4);
    for l in &m.mpcs {
        assert!((distance(&m, l.slave, l.master) - 0.074).abs() < 1e-12);
        assert!((m.nodes[l.master].x[1] - (offset.rail_y() - 0.074)).abs() < 1e-12);
    }

    // Bolt positions given: the bolted rail nodes sit there.
    let placed = JointedRail2dParams {
        joint_bar_bolt_positions: vec![0.25, -0.1, 0.1, -0.25],
        ..Default::default()
    };
    let m = read(&placed);
    let mut at: Vec<f64> = members(&m, "BOLTS", true)
        .iter()
        .map(|&n| m.nodes[n].x[0] - placed.joint_x)
        .collect();
    at.sort_by(f64::total_cmp);
    for (x, e) in at.iter().zip([-0.25, -0.1, 0.1, 0.25]) {
        assert!((x - e).abs() < 1e-12, "{at:?}");
    }

    // What a doc line excludes is an error naming the key.
    for (text, key) in [
        ("joint_bars = 0", "joint_bars"),
        (
            "joint_bar_connection = \"pinned\"\njoint_bar_offset = -0.05",
            "joint_bar_connection",
        ),
        (
            "joint_bar_connection = \"tied\"\nrail_ends_joined = true",
            "rail_ends_joined",
        ),
        (
            "joint_bar_bolt_positions = [0.002, 0.1]",
            "joint_bar_bolt_positions",
        ),
        (
            "joint_bar_bolt_positions = [0.05, 0.1]",
            "joint_bar_bolt_positions",
        ),
        (
            "joint_bar_bolt_positions = [-0.1, 0.4]",
            "joint_bar_bolt_positions",
        ),
        ("joint_history_interval = 0", "joint_history_interval"),
    ] {
        let e = JointedRail2dParams::from_toml(text, "bad.toml")
            .expect_err(&format!("{text} was accepted"));
        assert!(e.to_string().contains(key), "{text}: {e}");
    }
}

#[test]
fn the_crossing_is_its_own_step_with_a_finer_history() {
    use railfe::model::OutputInterval;
    let p = JointedRail2dParams::default();
    let m = read(&p);
    let names: Vec<&str> = m.steps.iter().map(|s| s.name.as_str()).collect();
    assert_eq!(names, ["settle", "accelerate", "run", "cross", "depart"]);
    let period = |k: usize| m.steps[k].explicit.time_period;
    // The running steps add up to the run; the crossing covers +-0.5 m of one wheel's
    // travel, 1 m / V, to the 1 ns the periods are rounded to.
    assert!((period(2) + period(3) + period(4) - (p.run_time - p.accelerate_time)).abs() < 3e-9);
    assert!((period(3) - 2.0 * p.joint_history_window / p.speed).abs() < 2e-9);
    // The crossing starts when the wheel is joint_history_window before the joint: the
    // wheel starts at start_x and lags a constant-speed one by V accelerate_time / 2.
    let start = p.settle_time + period(1) + period(2);
    let x = p.start_x + p.speed * (start - p.settle_time - 0.5 * p.accelerate_time);
    assert!(
        (x - (p.joint_x - p.joint_history_window)).abs() < 1e-6,
        "{x}"
    );
    for (k, dt) in [
        (2, p.history_interval),
        (3, p.joint_history_interval),
        (4, p.history_interval),
    ] {
        assert!(m.steps[k]
            .history_outputs
            .iter()
            .all(|h| h.interval == OutputInterval::TimeInterval(dt)));
    }
    // The pads near the joint: 4 seats at a suspended joint within two spacings
    // (+-0.25, +-0.75 m), a spring and a dashpot each.
    assert_eq!(members(&m, "JOINT-PADS", false).len(), 8);
}
