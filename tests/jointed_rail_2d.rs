//! The README's default example, the 2D jointed-rail track at the thesis settings (issue 5):
//! the committed deck is what the generator writes, and a shortened run (the wheel starting
//! just before the joint) crosses the joint with an impact, loads the joint bar and keeps
//! its energy balance. The full run is `cargo run --release` (about a minute); the studies
//! are `railfe validate jointed-rail-2d` (validation/jointed-rail-2d/).

mod common;
use common::*;
use railfe::mesh::jointed_rail_2d::{write_deck, JointedRail2dParams};
use railfe::post::impact::{impact_peaks, ImpactOptions};

#[test]
fn the_committed_default_deck_is_the_generators_output() {
    let committed = std::fs::read_to_string("inputs/jointed_rail_2d.inp").unwrap();
    let text = std::fs::read_to_string("inputs/jointed_rail_2d.toml").unwrap();
    let p = JointedRail2dParams::from_toml(&text, "inputs/jointed_rail_2d.toml").unwrap();
    assert_eq!(p, JointedRail2dParams::default());
    assert!(
        committed == write_deck(&p),
        "inputs/jointed_rail_2d.inp is stale: regenerate it with \
         `railfe mesh jointed-rail-2d inputs/jointed_rail_2d.toml -o inputs/jointed_rail_2d.inp`"
    );
}

#[test]
fn a_wheel_crossing_the_joint_gives_an_impact_and_loads_the_joint_bar() {
    // The thesis model with the wheel starting 1.2 m before the joint and running 0.5 m past
    // it (the full example starts 6 m before).
    let mut p = JointedRail2dParams::default();
    let approach = 1.2;
    p.start_x = p.joint_x - approach - 0.5 * p.speed * p.accelerate_time;
    p.run_time = p.accelerate_time + (approach + 0.5) / p.speed;
    p.field_interval = 0.02;
    let dir = out_dir("jointed_rail_2d_short");
    let out = run_deck(&write_deck(&p), &dir, "short", 2);
    assert!(out.aborted.is_none(), "{:?}", out.aborted);
    let h = Table::read(&dir.join("history.csv"));
    let t = h.time();
    let cfn = h.column("CFN:WHEEL-RAIL");
    let mises = h.column("MISES:max(JOINTBAR)");
    let t_run = p.settle_time;
    let t_joint = t_run + p.accelerate_time + approach / p.speed;
    // The settled force: the load less the small share the suspension spring takes while
    // the 62 t bogie barely moves (the generator's test checks it against its closed form);
    // the settled wheel carries the static load within 3 %.
    let settled: Vec<f64> = (0..t.len())
        .filter(|&i| t[i] > t_run - 0.01 && t[i] <= t_run)
        .map(|i| cfn[i])
        .collect();
    let p0 = settled.iter().sum::<f64>() / settled.len() as f64;
    assert!((p0 - p.wheel_load).abs() < 0.03 * p.wheel_load, "P0 {p0}");
    let peaks = impact_peaks(
        &t,
        &cfn,
        &ImpactOptions {
            start: Some(t_joint - 0.002),
            static_load: Some(p0),
            ..ImpactOptions::default()
        },
    )
    .unwrap();
    let bar_peak = (0..t.len())
        .filter(|&i| t[i] >= t_run)
        .map(|i| (mises[i], t[i]))
        .fold((0.0, 0.0), |m, x| if x.0 > m.0 { x } else { m });
    eprintln!(
        "short crossing: P0 {:.1} kN, P1 {:.1} kN at {:+.2} ms, P2 {:.1} kN at {:+.2} ms, joint bar {:.1} MPa at {:+.2} ms, energy error {:.2e}",
        p0 / 1e3,
        peaks.p1.value / 1e3,
        1e3 * (peaks.p1.time - t_joint),
        peaks.p2.value / 1e3,
        1e3 * (peaks.p2.time - t_joint),
        bar_peak.0 / 1e6,
        1e3 * (bar_peak.1 - t_joint),
        out.summary.max_energy_error
    );
    // The gap is an impact: both peaks well above the static load (the rail end's step
    // down then up; 10 % is above the flat rail's sleeper-passing ripple of ~7 %, see
    // tests/rolling_wheel.rs), P1 within the first few ms after the joint, P2 after it.
    assert!(peaks.p1.value > 1.1 * p0 && peaks.p2.value > 1.1 * p0);
    assert!(peaks.p1.time > t_joint - 0.002 && peaks.p1.time < t_joint + 0.005);
    assert!(peaks.p2.time > peaks.p1.time);
    // The joint bar carries the joint's bending moment when the wheel is over it: its
    // stress peaks within half a bar length (0.3 m, 9 ms at V) of the joint passage, at
    // the order of the Winkler moment P / (4 lambda) over its section modulus (hundreds of
    // MPa for the single 2D bar; validation/jointed-rail-2d/REPORT.md compares it with
    // the thesis).
    assert!(
        (bar_peak.1 - t_joint).abs() < 0.3 / p.speed,
        "bar peak at {}",
        bar_peak.1
    );
    assert!(bar_peak.0 > 50e6, "bar peak {}", bar_peak.0);
    assert!(out.summary.max_energy_error < 0.01);
}
