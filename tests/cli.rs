//! The command line as a user meets it: exit codes, messages, and the files of a run.

mod common;
use common::*;
use std::path::Path;
use std::process::Command;

fn railfe(args: &[&str]) -> (i32, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_railfe"))
        .args(args)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .expect("railfe runs");
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

#[test]
fn check_reports_size_mass_and_stable_increment_of_the_example() {
    let (code, stdout, _) = railfe(&["check", "inputs/hex_bar_impact.inp"]);
    assert_eq!(code, 0);
    assert!(stdout.contains("nodes      2025"), "{stdout}");
    assert!(stdout.contains("1280 C3D8R"), "{stdout}");
    // Mass of the bar: 7800 kg/m3 x 0.05 x 0.05 x 1 m = 19.5 kg.
    assert!(stdout.contains("mass       1.950000e1 kg"), "{stdout}");
    assert!(stdout.contains("stable dt"), "{stdout}");
}

#[test]
fn a_deck_error_exits_with_2_and_names_file_and_line() {
    let dir = out_dir("cli_deck_error");
    let deck = dir.join("bad.inp");
    std::fs::write(&deck, "*Heading\nbad\n*Node\n1, 0, 0, zero\n").unwrap();
    let (code, _, stderr) = railfe(&["run", deck.to_str().unwrap(), "--quiet"]);
    assert_eq!(code, 2, "{stderr}");
    assert!(stderr.contains("bad.inp:4"), "{stderr}");
}

#[test]
fn an_unstable_run_exits_with_3_says_when_and_where_and_keeps_its_output() {
    // A spring-mass with a fixed increment 1 % above its stability limit 2 sqrt(m/k) = 0.1 s:
    // the central-difference solution grows without bound.
    let dir = out_dir("cli_unstable");
    let deck = dir.join("unstable.inp");
    std::fs::write(
        &deck,
        "*Heading\nunstable\n*Node\n1, 0, 0, 0\n2, 1, 0, 0\n*Element, type=SPRINGA, elset=S\n1, 1, 2\n*Element, type=MASS, elset=M\n2, 2\n*Spring, elset=S\n800.\n*Mass, elset=M\n2.\n*Nset, nset=TIP\n2\n*Boundary\n1, ENCASTRE\n2, 2, 3\n*Initial Conditions, type=VELOCITY\nTIP, 1, 1.0\n*Step, name=free\n*Dynamic, Explicit, direct user control\n0.101, 1000.\n*Output, field, frequency=1\n*Node Output\nU\n*Output, history, frequency=1\n*Node Output, nset=TIP\nU1\n*End Step\n",
    )
    .unwrap();
    let out = dir.join("out");
    let (code, _, stderr) = railfe(&[
        "run",
        deck.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--quiet",
        // The increment is above the stable one on purpose: without the switch the run
        // refuses it before it starts (see the test below).
        "--allow-unstable-increment",
    ]);
    assert_eq!(code, 3, "{stderr}");
    assert!(stderr.contains("run aborted at t ="), "{stderr}");
    assert!(stderr.contains("increment"), "{stderr}");
    assert!(stderr.contains("node N2"), "{stderr}");
    // What was written up to the failure is kept and readable.
    let h = Table::read(&out.join("history.csv"));
    assert!(h.rows.len() > 3);
    assert!(std::fs::read_to_string(out.join("unstable.pvd"))
        .unwrap()
        .contains("unstable_00001.vtu"));
    assert!(std::fs::read_to_string(out.join("summary.json"))
        .unwrap()
        .contains("\"aborted\": \"run aborted"));
}

/// The spring-mass of the test above (stable limit 2 sqrt(m/k) = 0.1 s) with a fixed
/// increment `dt` and a step time `period`.
fn spring_mass(dir: &Path, dt: f64, period: f64) -> std::path::PathBuf {
    let deck = dir.join("spring.inp");
    std::fs::write(
        &deck,
        format!("*Heading\nspring\n*Node\n1, 0, 0, 0\n2, 1, 0, 0\n*Element, type=SPRINGA, elset=S\n1, 1, 2\n*Element, type=MASS, elset=M\n2, 2\n*Spring, elset=S\n800.\n*Mass, elset=M\n2.\n*Boundary\n1, ENCASTRE\n2, 2, 3\n*Step, name=free\n*Dynamic, Explicit, direct user control\n{dt}, {period}\n*End Step\n"),
    )
    .unwrap();
    deck
}

#[test]
fn check_and_run_refuse_a_fixed_increment_above_the_stable_one_unless_asked() {
    let dir = out_dir("cli_fixed_increment");
    // 2 sqrt(m/k) = 2 sqrt(2 / 800) = 0.1 s; 0.5 s is five times it (a pulse shorter than
    // that falls between increments).
    let deck = spring_mass(&dir, 0.5, 10.0);
    let d = deck.to_str().unwrap();
    let (code, _, stderr) = railfe(&["check", d]);
    assert_eq!(code, 2, "{stderr}");
    // The step's *Step line (17) is named; the message says how far above it is.
    assert!(stderr.contains("spring.inp:17"), "{stderr}");
    assert!(
        stderr.contains("5.000 times the stable estimate"),
        "{stderr}"
    );
    assert!(stderr.contains("--allow-unstable-increment"), "{stderr}");
    let out = dir.join("out");
    let (code, _, stderr) = railfe(&["run", d, "--out", out.to_str().unwrap(), "--quiet"]);
    assert_eq!(code, 2, "run refuses what check refuses: {stderr}");
    // Asked for, it passes check with a warning.
    let (code, stdout, _) = railfe(&["check", d, "--allow-unstable-increment"]);
    assert_eq!(code, 0);
    assert!(
        stdout.contains("5.000 times the stable estimate"),
        "{stdout}"
    );
    // At 0.95 of the limit (above the safety factor 0.9) it is a warning only.
    let deck = spring_mass(&dir, 0.095, 1.0);
    let (code, stdout, stderr) = railfe(&["check", deck.to_str().unwrap()]);
    assert_eq!(code, 0, "{stderr}");
    assert!(
        stdout.contains("0.950 times the stable estimate"),
        "{stdout}"
    );
}

#[test]
fn check_warns_of_a_step_of_more_than_1e8_increments() {
    let dir = out_dir("cli_many_increments");
    // 1e7 s at 0.05 s: 2e8 increments.
    let deck = spring_mass(&dir, 0.05, 1e7);
    let (code, stdout, stderr) = railfe(&["check", deck.to_str().unwrap()]);
    assert_eq!(code, 0, "{stderr}");
    assert!(stdout.contains("about 2.000e8 increments"), "{stdout}");
    let deck = spring_mass(&dir, 0.05, 1e5);
    let (_, stdout, _) = railfe(&["check", deck.to_str().unwrap()]);
    assert!(!stdout.contains("more than 1e8"), "{stdout}");
}

#[test]
fn check_factorises_a_frequency_step_as_the_run_would() {
    // Every node fixed: the run's *Frequency step has nothing to vibrate and stops; check
    // used to pass it.
    let dir = out_dir("cli_frequency_preflight");
    let deck = dir.join("fixed.inp");
    std::fs::write(
        &deck,
        "*Heading\nfixed\n*Node\n1, 0, 0, 0\n2, 1, 0, 0\n*Element, type=SPRINGA, elset=S\n1, 1, 2\n*Element, type=MASS, elset=M\n2, 2\n*Spring, elset=S\n800.\n*Mass, elset=M\n2.\n*Boundary\n1, ENCASTRE\n2, ENCASTRE\n*Step, name=modes\n*Frequency\n2\n*End Step\n",
    )
    .unwrap();
    let (code, _, stderr) = railfe(&["check", deck.to_str().unwrap()]);
    assert_eq!(code, 2, "{stderr}");
    assert!(stderr.contains("fixed.inp:17"), "{stderr}");
    assert!(stderr.contains("nothing can vibrate"), "{stderr}");
}

/// Read a .pvd and its frames with VTK's own reader (Debian's python3-vtk9, installed by
/// .ci/run) and return what it saw, one line per frame.
fn vtk_read(pvd: &Path) -> String {
    let script = r#"
import sys, os, xml.etree.ElementTree as ET
import vtk
pvd = sys.argv[1]
root = ET.parse(pvd).getroot()
for ds in root.iter('DataSet'):
    r = vtk.vtkXMLUnstructuredGridReader()
    r.SetFileName(os.path.join(os.path.dirname(pvd), ds.get('file')))
    r.Update()
    g = r.GetOutput()
    pd, cd = g.GetPointData(), g.GetCellData()
    names = sorted([pd.GetArrayName(i) for i in range(pd.GetNumberOfArrays())] + [cd.GetArrayName(i) for i in range(cd.GetNumberOfArrays())])
    s = cd.GetArray('S')
    print(ds.get('timestep'), g.GetNumberOfPoints(), g.GetNumberOfCells(), ','.join(names), s.GetNumberOfComponents() if s else 0)
"#;
    let out = Command::new("/usr/bin/python3")
        .args(["-c", script, pvd.to_str().unwrap()])
        .output()
        .expect("run /usr/bin/python3");
    assert!(
        out.status.success(),
        "VTK could not read the frames (install VTK with `apt-get install python3-vtk9`): {}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8_lossy(&out.stdout).into_owned()
}

#[test]
fn the_hex_bar_example_runs_and_its_frames_open_in_vtk() {
    let dir = out_dir("cli_example");
    let (code, stdout, stderr) = railfe(&[
        "run",
        "inputs/hex_bar_impact.inp",
        "--out",
        dir.to_str().unwrap(),
        "--quiet",
    ]);
    assert_eq!(code, 0, "{stderr}");
    assert!(stdout.contains("hex_bar_impact.pvd"), "{stdout}");
    let frames = vtk_read(&dir.join("hex_bar_impact.pvd"));
    let lines: Vec<&str> = frames.lines().collect();
    // number interval=40 over the step: 41 frames, from t = 0 to t = 4e-4 s.
    assert_eq!(lines.len(), 41, "{frames}");
    for l in &lines {
        let f: Vec<&str> = l.split_whitespace().collect();
        assert_eq!(f[1], "2025");
        assert_eq!(f[2], "1280");
        // PART and the SET_ flags of the deck's element sets tag every cell (issue 16).
        assert_eq!(
            f[3],
            "A,ELEMENT_ID,MISES,NODE_ID,PART,RF,S,SET_BAR,SET_MID-SLICE,U,V"
        );
        assert_eq!(f[4], "6");
    }
    assert_eq!(
        lines[40]
            .split_whitespace()
            .next()
            .unwrap()
            .parse::<f64>()
            .unwrap(),
        4e-4
    );
    // The bar's stress pulse, sigma = rho c v = 7800 x sqrt(2.1e11 / 7800) x 2 = 81 MPa in
    // one-dimensional (bar) theory; at the mid-slice the 3D solution of a 4 x 4 element
    // section overshoots it a little: within 20 %.
    let h = Table::read(&dir.join("history.csv"));
    let smin = h
        .column("S33:min(MID-SLICE)")
        .iter()
        .cloned()
        .fold(0.0, f64::min);
    let bar = 7800.0 * (2.1e11_f64 / 7800.0).sqrt() * 2.0;
    assert!(
        (smin + bar).abs() < 0.2 * bar,
        "mid-slice S33 {smin:e} vs -{bar:e}"
    );
}

#[test]
fn check_names_the_elements_with_the_smallest_increments() {
    // Three 1 m x 1 m C3D8R bricks along z, the middle one 0.25 m long: its increment is
    // the smallest (about a quarter of the others': the breathing mode scales with 1/L of
    // the shortest edge), so it comes first, then the other two in element order.
    let dir = out_dir("cli_smallest");
    let deck = dir.join("bricks.inp");
    let z = [0.0, 1.0, 1.25, 2.25];
    let mut text = String::from("*Heading\nbricks\n*Node\n");
    for (k, zk) in z.iter().enumerate() {
        for (j, (x, y)) in [(0.0, 0.0), (1.0, 0.0), (1.0, 1.0), (0.0, 1.0)]
            .iter()
            .enumerate()
        {
            text += &format!("{}, {x}, {y}, {zk}\n", 4 * k + j + 1);
        }
    }
    text += "*Element, type=C3D8R, elset=B\n";
    for e in 0..3 {
        let n: Vec<String> = (0..8).map(|i| (4 * e + i + 1).to_string()).collect();
        text += &format!("{}, {}\n", e + 1, n.join(", "));
    }
    text += "*Solid Section, elset=B, material=M\n*Material, name=M\n*Density\n7800.\n*Elastic\n2.1e11, 0.3\n*Step\n*Dynamic, Explicit\n, 1e-3\n*End Step\n";
    std::fs::write(&deck, text).unwrap();
    let (code, stdout, stderr) = railfe(&["check", deck.to_str().unwrap()]);
    assert_eq!(code, 0, "{stderr}");
    let line = stdout
        .lines()
        .find(|l| l.starts_with("smallest"))
        .unwrap_or_else(|| panic!("{stdout}"));
    let names: Vec<&str> = line
        .trim_start_matches("smallest")
        .split(',')
        .map(|p| p.split_whitespace().next().unwrap())
        .collect();
    assert_eq!(names, ["E2", "E1", "E3"], "{line}");
    // The first is the element that sets the stable estimate.
    assert!(stdout.contains("set by element E2 (C3D8R)"), "{stdout}");
}

#[test]
fn mesh_without_an_output_file_writes_to_stdout_and_leaves_the_committed_deck() {
    // Issue 16: `railfe mesh jointed-rail-2d v160.toml` (no -o) overwrote the committed
    // example deck. Now it prints the deck.
    let committed = Path::new(env!("CARGO_MANIFEST_DIR")).join("inputs/jointed_rail_2d.inp");
    let before = std::fs::read(&committed).unwrap();
    let modified = std::fs::metadata(&committed).unwrap().modified().unwrap();
    let dir = out_dir("cli_mesh_stdout");
    let params = dir.join("v160.toml");
    std::fs::write(&params, "speed = 44.44\n").unwrap();
    let (code, stdout, stderr) = railfe(&["mesh", "jointed-rail-2d", params.to_str().unwrap()]);
    assert_eq!(code, 0, "{stderr}");
    assert!(
        stdout.starts_with("*Heading"),
        "{}",
        &stdout[..200.min(stdout.len())]
    );
    assert!(stdout.contains("speed = 44.44"));
    assert_eq!(std::fs::read(&committed).unwrap(), before);
    assert_eq!(
        std::fs::metadata(&committed).unwrap().modified().unwrap(),
        modified
    );
    // With -o it writes where it is told.
    let deck = dir.join("v160.inp");
    let (code, stdout, stderr) = railfe(&[
        "mesh",
        "jointed-rail-2d",
        params.to_str().unwrap(),
        "-o",
        deck.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{stderr}");
    assert!(stdout.contains("v160.inp"), "{stdout}");
    assert!(std::fs::read_to_string(&deck)
        .unwrap()
        .contains("speed = 44.44"));
}

#[test]
fn a_rerun_removes_stale_frames_and_warnings_go_to_the_msg_file() {
    let dir = out_dir("cli_rerun");
    let deck = dir.join("bar.inp");
    let mesh = Path::new(env!("CARGO_MANIFEST_DIR")).join("meshes/hex_bar_4x4x80.inp");
    let text = std::fs::read_to_string("inputs/hex_bar_impact.inp")
        .unwrap()
        .replace("../meshes/hex_bar_4x4x80.inp", mesh.to_str().unwrap());
    let step_line = text.lines().position(|l| l.starts_with("*Step")).unwrap() + 1;
    let text = text.replacen("*Step, name=Impact", "*Step, name=Impact, nlgeom=YES", 1);
    std::fs::write(&deck, text).unwrap();
    let out = dir.join("out");
    let run = || {
        railfe(&[
            "run",
            deck.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
            "--quiet",
        ])
    };
    let (code, _, stderr) = run();
    assert_eq!(code, 0, "{stderr}");
    let frames = |dir: &Path| -> Vec<String> {
        let mut v: Vec<String> = std::fs::read_dir(dir)
            .unwrap()
            .map(|e| e.unwrap().file_name().into_string().unwrap())
            .filter(|n| n.ends_with(".vtu"))
            .collect();
        v.sort();
        v
    };
    let first = frames(&out);
    assert!(first.len() > 2, "{first:?}");
    // Frames of an earlier, longer run of the same job, and another job's frame.
    std::fs::write(out.join("bar_00999.vtu"), "stale").unwrap();
    std::fs::write(out.join("bar_envelope_00007.vtu"), "stale").unwrap();
    std::fs::write(out.join("other_00000.vtu"), "another job").unwrap();
    let (code, _, stderr) = run();
    assert_eq!(code, 0, "{stderr}");
    let mut expected = first.clone();
    expected.push("other_00000.vtu".to_string());
    expected.sort();
    assert_eq!(frames(&out), expected);

    // The deck's warning, with its file and line, is in bar.msg; the .sta names the file.
    let msg = std::fs::read_to_string(out.join("bar.msg")).unwrap();
    assert!(
        msg.contains(&format!("bar.inp:{step_line}")) && msg.contains("nlgeom"),
        "{msg}"
    );
    let sta = std::fs::read_to_string(out.join("bar.sta")).unwrap();
    let last = sta.lines().last().unwrap();
    assert!(
        last.starts_with("# ") && last.contains("warning") && last.ends_with("bar.msg"),
        "{sta}"
    );
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    assert!(summary["files"]["msg"]
        .as_str()
        .unwrap()
        .ends_with("bar.msg"));
}

#[test]
fn validate_reuse_without_its_runs_stops_and_leaves_the_report() {
    // A report directory holding a report and only the base case's run: --reuse must
    // name the runs it lacks and write nothing (no run, no report).
    let dir = out_dir("cli_validate_reuse");
    let committed =
        Path::new(env!("CARGO_MANIFEST_DIR")).join("validation/jointed-rail-2d/REPORT.md");
    let before = std::fs::read(&committed).unwrap();
    std::fs::write(dir.join("REPORT.md"), &before).unwrap();
    let base = dir.join("runs/base");
    std::fs::create_dir_all(&base).unwrap();
    std::fs::write(base.join("summary.json"), "{}").unwrap();
    std::fs::write(base.join("history.csv"), "time\n").unwrap();
    let (code, stdout, stderr) = railfe(&[
        "validate",
        "jointed-rail-2d",
        "--dir",
        dir.to_str().unwrap(),
        "--reuse",
        "--threads",
        "1",
    ]);
    assert_eq!(code, 1, "{stdout}{stderr}");
    assert!(stderr.contains("validate --reuse"), "{stderr}");
    for missing in [
        "speed-60kmh",
        "pad-50MNm",
        "supported",
        "step-joint",
        "step-continuous",
    ] {
        assert!(stderr.contains(missing), "{missing} not named: {stderr}");
    }
    assert!(
        !stderr.contains("(base,"),
        "the base run is there: {stderr}"
    );
    assert!(stderr.contains("the report was not written"), "{stderr}");
    assert!(!stderr.contains("case 1/"), "a case was started: {stderr}");
    assert_eq!(std::fs::read(dir.join("REPORT.md")).unwrap(), before);
    assert_eq!(std::fs::read(&committed).unwrap(), before);
    assert!(!dir.join("runs/speed-60kmh").exists());
}
