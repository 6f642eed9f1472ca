//! Real ABAQUS decks written by other people (../shared/realdecks, see its SOURCES.md),
//! read unmodified with `railfe::deck::read`: each deck whose features are all in railfe's
//! scope must read, pass `railfe check` (the run's preflight) and run to its end; every
//! other one must be refused at the one feature that stops it, named in the message. The
//! test prints the table (deck, result, wall time, energy error, stopping feature) that
//! validation/README.md shows; it is skipped when the decks are absent (they are not part
//! of the project, and are never copied into it).

use std::path::PathBuf;

/// What reading a deck must give.
enum Expected {
    /// Reads, with at least this many warnings (requests railfe skips).
    Reads,
    /// Refused; the message names the feature.
    Refused(&'static str),
}

use Expected::{Reads, Refused};

/// (directory, expected result, the feature in words for the table).
const DECKS: &[(&str, Expected, &str)] = &[
    (
        "05_jc_ti64_builtin",
        Refused("*Damage Initiation is not supported"),
        "*Damage Initiation (Johnson-Cook damage; also *Plastic, hardening=JOHNSON COOK, *Rate Dependent, *Fixed Mass Scaling)",
    ),
    (
        "06_vumat_cube",
        Refused("*User Material is not supported"),
        "*User Material (VUMAT)",
    ),
    (
        "07_pyvumat_flat",
        Refused("*User Material is not supported"),
        "*USER MATERIAL (VUMAT)",
    ),
    (
        "08_taylor3d",
        Refused("element type C3D8RT is not supported"),
        "C3D8RT elements (coupled temperature-displacement)",
    ),
    (
        "09_taylor_axi",
        Refused("element type CAX4RT is not supported"),
        "CAX4RT elements (axisymmetric, coupled temperature-displacement)",
    ),
    (
        "12_ccx_anipla_exp",
        Refused("type=ORTHO is not supported"),
        "*ELASTIC, TYPE=ORTHO (anisotropic elasticity)",
    ),
    ("13_ccx_dyncubeexp", Reads, ""),
    (
        "14_ccx_contact15",
        Refused("type=MASSLESS is not supported"),
        "*CONTACT PAIR, TYPE=MASSLESS (CalculiX massless contact)",
    ),
    ("15_ccx_beamnldye", Reads, ""),
    (
        "16_ccx_scheibejc",
        Refused("hardening=JOHNSON COOK is not supported"),
        "*PLASTIC, HARDENING=JOHNSON COOK",
    ),
    (
        "17_ccx_dashpot5",
        Refused("only *Dynamic, Explicit is supported"),
        "*DYNAMIC without EXPLICIT (implicit dynamics)",
    ),
    (
        "18_ccx_zerovel_b31",
        Refused("only *Dynamic, Explicit is supported"),
        "*DYNAMIC without EXPLICIT (implicit dynamics)",
    ),
    (
        "19_ccx_mass2",
        Refused("element type C3D20R is not supported"),
        "C3D20R elements (quadratic bricks)",
    ),
    (
        "20_ccx_discrete_ms",
        Refused("*Steady State Dynamics is not supported"),
        "*STEADY STATE DYNAMICS (second step)",
    ),
    (
        "27_rail_pad_mesh",
        Refused("element type C3D10 is not supported"),
        "C3D10 elements (quadratic tetrahedra); mesh only, no step",
    ),
    (
        "28_graphite_bricks",
        Refused("the deck has no *Step"),
        "no *Step (mesh and materials only)",
    ),
];

fn realdecks() -> Option<PathBuf> {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../shared/realdecks");
    dir.is_dir().then_some(dir)
}

/// The deck file of a deck directory (the one .inp in it).
fn deck_in(dir: &std::path::Path) -> PathBuf {
    let mut decks: Vec<PathBuf> = std::fs::read_dir(dir)
        .unwrap()
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x.eq_ignore_ascii_case("inp")))
        .collect();
    decks.sort();
    assert_eq!(decks.len(), 1, "{}: {decks:?}", dir.display());
    decks.remove(0)
}

#[test]
fn real_decks_read_or_name_the_feature_that_stops_them() {
    let Some(root) = realdecks() else {
        eprintln!("../shared/realdecks is absent: skipped");
        return;
    };
    let mut table = String::from("| deck | result | stopping feature |\n| --- | --- | --- |\n");
    let mut failures = Vec::new();
    let mut seen = Vec::new();
    for entry in std::fs::read_dir(&root).unwrap().filter_map(Result::ok) {
        if entry.path().is_dir() {
            seen.push(entry.file_name().to_string_lossy().into_owned());
        }
    }
    seen.sort();
    for name in &seen {
        let Some((_, expected, feature)) = DECKS.iter().find(|(d, _, _)| d == name) else {
            failures.push(format!(
                "{name}: a deck this test does not know (add it to DECKS)"
            ));
            continue;
        };
        let path = deck_in(&root.join(name));
        let started = std::time::Instant::now();
        let result = railfe::deck::read(&path);
        let ms = started.elapsed().as_secs_f64() * 1e3;
        let row = match (&result, expected) {
            (Ok(m), Reads) => match check_and_run(m, name) {
                Ok(ran) => format!(
                    "reads ({} nodes, {} elements, {} steps, {} warnings; {ms:.0} ms), check passes, runs: {ran}",
                    m.nodes.len(),
                    m.elements.len(),
                    m.steps.len(),
                    m.warnings.len()
                ),
                Err(e) => {
                    failures.push(format!("{name}: {e}"));
                    format!("reads, then fails: {e}")
                }
            },
            (Err(e), Refused(fragment)) if e.message.contains(fragment) => {
                if e.origin.line == 0 {
                    failures.push(format!("{name}: refused without a line: {e}"));
                }
                format!("refused at line {}: {}", e.origin.line, e.message)
            }
            (Ok(_), Refused(fragment)) => {
                failures.push(format!(
                    "{name}: read, expected a refusal naming '{fragment}'"
                ));
                "reads (unexpected)".into()
            }
            (Err(e), _) => {
                failures.push(format!("{name}: {e}"));
                format!("refused (unexpected): {e}")
            }
        };
        let row: String = row.chars().take(240).collect();
        table.push_str(&format!(
            "| {name} | {} | {feature} |\n",
            row.replace('|', "\\|")
        ));
    }
    for (name, _, _) in DECKS {
        if !seen.iter().any(|s| s == name) {
            failures.push(format!("{name}: listed but absent from {}", root.display()));
        }
    }
    println!("{table}");
    assert!(failures.is_empty(), "{}\n{table}", failures.join("\n"));
}

/// `railfe check`, then `railfe run` (quiet, one thread, into the target dir): the
/// increments, wall time and energy-balance error.
fn check_and_run(model: &railfe::model::Model, name: &str) -> Result<String, String> {
    railfe::preflight::check(model, 0.9, false).map_err(|e| format!("check: {e}"))?;
    let dir = std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join(format!("realdeck_{name}"));
    let _ = std::fs::remove_dir_all(&dir);
    let mut opts = railfe::run::RunOptions::new(dir, name);
    opts.quiet = true;
    opts.threads = 1;
    let out = railfe::run::run(model.clone(), &opts).map_err(|e| format!("run: {e}"))?;
    if let Some(e) = &out.aborted {
        return Err(format!("run aborted: {e}"));
    }
    let s = &out.summary;
    if s.max_energy_error > railfe::energy::ENERGY_ERROR_LIMIT {
        return Err(format!("energy error {:.3e}", s.max_energy_error));
    }
    Ok(format!(
        "{} increments, wall {:.3} s, energy error {:.1e}",
        s.increments, s.wall_time_s, s.max_energy_error
    ))
}

/// The CalculiX spring-mass-dashpot deck (dashpot5.inp) says in its header: spring 10,
/// c = 1e-5, mass 6.24e-11 (the C3D8 block, 0.2^3 x 7.8e-9, tied to node 2 in x by eight
/// *Equation lines), half period 8.01e-6, max 0.6105. It is an implicit deck (`*DYNAMIC,
/// direct`, which railfe refuses); read here with that one line as `*DYNAMIC, EXPLICIT`
/// and a history request for node 2, in memory, everything else as published. Closed
/// form (step load F = 4 x 1 on a damped SDOF, Clough and Penzien): zeta = c / (2 sqrt(k
/// m)) = 0.2002, peak (F / k)(1 + exp(-zeta pi / sqrt(1 - zeta^2))) = 0.6105 at
/// pi / (omega sqrt(1 - zeta^2)) = 8.01e-6 s. Tolerances: 0.1 % on the peak (the C3D8
/// sets dt = 1.9e-8 s, omega dt = 0.008), 0.3 % on its time (one increment is 0.24 %).
#[test]
fn calculix_spring_dashpot_first_peak() {
    let Some(root) = realdecks() else {
        eprintln!("../shared/realdecks is absent: skipped");
        return;
    };
    let path = deck_in(&root.join("17_ccx_dashpot5"));
    let text = std::fs::read_to_string(&path).unwrap();
    assert!(
        text.contains("*DYNAMIC,direct\n"),
        "the published deck changed"
    );
    let text = text
        .replace("*DYNAMIC,direct\n", "*DYNAMIC,EXPLICIT\n")
        .replace(
            "*END STEP",
            "*Output, history, frequency=1\n*Node Output, nset=N2\nU1\n*END STEP",
        );
    let model = railfe::deck::reader::read_str(&text, "dashpot5_explicit.inp").unwrap();
    let dir = std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join("realdeck_dashpot5");
    let _ = std::fs::remove_dir_all(&dir);
    let mut opts = railfe::run::RunOptions::new(dir.clone(), "dashpot5");
    opts.quiet = true;
    opts.threads = 1;
    let out = railfe::run::run(model, &opts).unwrap();
    assert!(out.aborted.is_none());
    let csv = std::fs::read_to_string(dir.join("history.csv")).unwrap();
    let rows: Vec<(f64, f64)> = csv
        .lines()
        .skip(1)
        .map(|l| {
            let f: Vec<f64> = l.split(',').map(|x| x.parse().unwrap()).collect();
            (f[0], f[1])
        })
        .collect();
    let i = (1..rows.len() - 1)
        .find(|&i| rows[i].1 >= rows[i - 1].1 && rows[i].1 > rows[i + 1].1)
        .unwrap();
    let (k, c, m, f) = (10.0f64, 1e-5f64, 6.24e-11f64, 4.0f64);
    let zeta = c / (2.0 * (k * m).sqrt());
    let omega = (k / m).sqrt();
    let peak = f / k * (1.0 + (-zeta * std::f64::consts::PI / (1.0 - zeta * zeta).sqrt()).exp());
    let at = std::f64::consts::PI / (omega * (1.0 - zeta * zeta).sqrt());
    eprintln!(
        "dashpot5: first peak {:.4} at {:.3e} s (closed form {peak:.4} at {at:.3e} s; the deck says 0.6105 at 8.01e-6 s), energy error {:.1e}",
        rows[i].1, rows[i].0, out.summary.max_energy_error
    );
    assert!((peak - 0.6105).abs() < 1e-4 && (at - 8.01e-6).abs() < 1e-8);
    assert!(
        (rows[i].1 - peak).abs() < 1e-3 * peak,
        "{} vs {peak}",
        rows[i].1
    );
    assert!((rows[i].0 - at).abs() < 3e-3 * at, "{} vs {at}", rows[i].0);
    assert!(out.summary.max_energy_error < 1e-3);
}
