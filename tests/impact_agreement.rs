//! One impact definition (issue 16): on one small run of the generated jointed-rail track,
//! the run summary `railfe run` prints, summary.json's `impact` and `railfe post impact DIR`
//! (no options) give the same P0, P1, t1, P2, t2; and the energy line reports the ETOTAL
//! drift against the deformable bodies' energies.

use std::path::Path;
use std::process::Command;

fn railfe(args: &[&str]) -> String {
    let out = Command::new(env!("CARGO_BIN_EXE_railfe"))
        .args(args)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .expect("railfe runs");
    let stdout = String::from_utf8_lossy(&out.stdout).into_owned();
    assert!(
        out.status.success(),
        "railfe {args:?}: {stdout}\n{}",
        String::from_utf8_lossy(&out.stderr)
    );
    stdout
}

/// The number after `key = ` in `line`, e.g. `P1 = 145.40 kN` -> 145.40.
fn number_after(line: &str, key: &str) -> f64 {
    let rest = &line[line.find(key).unwrap_or_else(|| panic!("{key} in {line}")) + key.len()..];
    let word: String = rest
        .trim_start()
        .chars()
        .take_while(|c| c.is_ascii_digit() || matches!(c, '.' | '-' | '+' | 'e'))
        .collect();
    word.parse().unwrap_or_else(|_| panic!("{key} in {line}"))
}

#[test]
fn run_summary_summary_json_and_post_impact_agree() {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("impact_agreement");
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    // The default track with the wheel starting 1.2 m before the joint and running 0.3 m
    // past it, a shorter settling step, few frames (about 12 s on two threads).
    let params = dir.join("short.toml");
    std::fs::write(
        &params,
        "start_x = 10.466666\nrun_time = 0.065\nsettle_time = 0.07\nsettle_ramp = 0.04\n\
         field_interval = 0.05\n",
    )
    .unwrap();
    let deck = dir.join("short.inp");
    let (params, deck_s) = (params.to_str().unwrap(), deck.to_str().unwrap());
    railfe(&["mesh", "jointed-rail-2d", params, "-o", deck_s]);
    let out = dir.join("run");
    let out_s = out.to_str().unwrap();
    let printed = railfe(&["run", deck_s, "--out", out_s, "--quiet", "--threads", "2"]);
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    let from_summary = &summary["impact"];
    let posted: serde_json::Value =
        serde_json::from_str(&railfe(&["post", "impact", out_s, "--json"])).unwrap();
    eprintln!("{printed}");

    // summary.json and `post impact` are the same object, to the last digit.
    assert!(from_summary.is_object(), "{summary}");
    assert_eq!(from_summary, &posted);
    let c = &posted["CFN:WHEEL-RAIL"];
    let num = |key: &str| c[key].as_f64().unwrap_or_else(|| panic!("{key} in {c}"));
    let arrival = c["passage"]["arrival"].as_f64().unwrap();

    // The printed summary says the same, to the digits it prints (kN to 0.01, ms to 0.001).
    let line = printed
        .lines()
        .find(|l| l.starts_with("  impact    CFN:WHEEL-RAIL:"))
        .unwrap_or_else(|| panic!("no impact line in\n{printed}"));
    for (key, json_key, scale) in [
        ("P0 =", "P0", 1e-3),
        ("P1 =", "P1", 1e-3),
        ("P2 =", "P2", 1e-3),
    ] {
        let shown = number_after(line, key);
        assert!(
            (shown - scale * num(json_key)).abs() <= 0.005 + 1e-9,
            "{key} {shown} vs {}",
            num(json_key)
        );
    }
    let after = |key: &str| number_after(&line[line.find(key).unwrap()..], " at ");
    for (key, json_key) in [("P1 =", "t1"), ("P2 =", "t2")] {
        let shown = after(key);
        assert!(
            (shown - 1e3 * (num(json_key) - arrival)).abs() <= 0.0005 + 1e-9,
            "{key} at {shown} ms vs {}",
            num(json_key)
        );
    }
    let joint = printed
        .lines()
        .find(|l| l.starts_with("  joint     x ="))
        .unwrap();
    assert!((number_after(joint, "x =") - 12.0).abs() < 1e-9, "{joint}");

    // The frame is the run's: the wheel at the joint 1.2 m after reaching full speed
    // (start of the running step + 1.2 m / V, the smooth-step start lagging V t_acc / 2,
    // which start_x absorbs), P0 over the running step's approach only.
    let run_start = 0.07 + 0.02;
    assert!(
        (arrival - (run_start + 1.2 / 33.33)).abs() < 0.5e-3,
        "{arrival}"
    );
    // The wheel reaches the joint in the generator's `cross` step (the running step's part
    // with the finer history); `run` before it only differs in its output, so P0 is
    // measured back to the start of `run`.
    assert_eq!(c["running_step"], "cross");
    let window = c["P0_window"].as_array().unwrap();
    assert!(
        (window[0].as_f64().unwrap() - run_start).abs() < 1e-9,
        "{c}"
    );
    // The settled wheel load: the 125 kN applied less the suspension's small share, and the
    // gap is an impact above it (tests/jointed_rail_2d.rs).
    assert!((num("P0") - 125e3).abs() < 0.03 * 125e3, "{c}");
    assert!(num("P1") > 1.1 * num("P0") && num("P2") > num("P0"), "{c}");

    // The energy line: ETOTAL drift against the deformable bodies' energies and all.
    let energy = printed
        .lines()
        .find(|l| l.starts_with("  energy    ETOTAL drift"))
        .unwrap_or_else(|| panic!("no energy check in\n{printed}"));
    assert!(energy.contains("of the deformable-body energies") && energy.contains("largest jump"));
    // The figures list in summary.json is what was drawn, framed by the same impact.
    let plots: Vec<&str> = summary["files"]["plots"]
        .as_array()
        .unwrap()
        .iter()
        .map(|p| p.as_str().unwrap())
        .collect();
    assert_eq!(plots.len(), 3, "{plots:?}");
    assert!(plots[0].ends_with("forces_and_stress.png") && plots[2].ends_with("energy.png"));
    // The track's displacements (the generator's rail, sleeper and ballast points).
    assert!(plots[1].ends_with("displacements_and_section_forces.png"));
}
