//! A run stopped after any increment, its `State` written out and read back, continues to
//! the same bits as a run that never stopped (issue 9): the rows of history.csv and
//! energy.csv of the two halves are exactly the rows of the whole run.

mod common;
use common::*;
use railfe::run::{self, RunControl, RunOptions};
use railfe::state::State;
use std::path::Path;

/// Two steps on one model that exercises every kind of state: a Mises cube pulled in z
/// (stress, plastic strain, hourglass modes), a SPRINGA bolt pretensioned through an
/// amplitude in step 1 and fixed in step 2 (free length), a B31 cantilever whose tip is
/// moved by a displacement boundary that ramps over each step (the ramp's start value),
/// a rigid body spinning under a moment (rotation), and mass-proportional damping.
fn deck() -> String {
    format!(
        "*Heading\nrestart\n{cube}\
*Node\n201, 1, 0, 0\n202, 1.2, 0, 0\n301, 2, 0, 0\n302, 2.25, 0, 0\n303, 2.5, 0, 0\n401, 4, 0, 0\n402, 4.3, 0, 0\n\
*Element, type=SPRINGA, elset=BOLT\n500, 201, 202\n*Spring, elset=BOLT\n1e6\n\
*Element, type=MASS, elset=BOLT-MASS\n501, 202\n*Mass, elset=BOLT-MASS\n2.\n\
*Element, type=B31, elset=BEAM\n600, 301, 302\n601, 302, 303\n\
*Beam Section, elset=BEAM, material=STEEL, section=RECT\n0.02, 0.02\n0, 0, -1\n\
*Element, type=MASS, elset=RB-MASS\n700, 401\n*Mass, elset=RB-MASS\n5.\n\
*Element, type=ROTARYI, elset=RB-J\n701, 401\n*Rotary Inertia, elset=RB-J\n0.1, 0.2, 0.3\n\
*Nset, nset=RB\n402\n*Rigid Body, ref node=401, pin nset=RB\n\
*Solid Section, elset=ALL, material=PLATE\n\
*Material, name=PLATE\n*Density\n7800.\n*Elastic\n2.1e11, 0.3\n*Plastic\n5.2e8, 0.\n5.4e8, 0.01\n*Damping, alpha=20.\n\
*Material, name=STEEL\n*Density\n7800.\n*Elastic\n2.1e11, 0.3\n\
*Amplitude, name=RAMP, definition=SMOOTH STEP\n0, 0, 2e-4, 1\n\
*Amplitude, name=PRE, definition=SMOOTH STEP\n0, 0, 3e-4, 1\n\
*Boundary\nZ0, 3, 3\nX0, 1, 1\nY0, 2, 2\n201, ENCASTRE\n202, 2, 3\n301, ENCASTRE\n401, 1, 3\n\
*Step, name=pull\n*Dynamic, Explicit\n, 6e-4\n\
*Boundary, type=VELOCITY, amplitude=RAMP\nZ1, 3, 3, 1.0\n\
*Boundary\n303, 2, 2, 1e-3\n\
*Bolt Load, name=B1, elset=BOLT, amplitude=PRE\n500.\n\
*Cload\n401, 6, 2.0\n\
*Output, history, time interval=2e-6\n*Element Output, elset=ALL\nS33, PEEQ, MISES\n\
*Element Output, elset=BOLT\nS11\n*Element Output, elset=BEAM\nMISES\n\
*Node Output, nset=Z1\nU3, V3\n*Node Output, nset=RB\nU1, U2, V1\n*Energy Output\n\
*End Step\n\
*Step, name=hold\n*Dynamic, Explicit\n, 4e-4\n*Bolt Load, name=B1, elset=BOLT, fix\n\
*Boundary\n303, 2, 2, -1e-3\n*End Step\n",
        cube = hex_grid("C3D8R", [2, 1, 1], [0.2, 0.1, 0.1])
    )
}

fn options(dir: &Path, threads: usize) -> RunOptions {
    let mut opts = RunOptions::new(dir.to_path_buf(), "restart");
    opts.threads = threads;
    opts.quiet = true;
    opts
}

fn rows(dir: &Path, file: &str) -> Vec<String> {
    std::fs::read_to_string(dir.join(file))
        .unwrap()
        .lines()
        .skip(1)
        .map(str::to_string)
        .collect()
}

/// A block sliding under gravity on a rigid plane with Coulomb friction (contact closed
/// flags, friction forces, search anchors), yielding under its own weight (plasticity).
fn sliding_deck() -> String {
    format!(
        "*Heading\nsliding block\n{}*Node\n1001, -1, -1, 0\n1002, 2, -1, 0\n1003, 2, 1, 0\n1004, -1, 1, 0\n1005, 0.5, 0, 0\n*Element, type=R3D4, elset=PLANE\n1001, 1001, 1002, 1003, 1004\n*Nset, nset=PLANE-REF\n1005\n*Rigid Body, ref node=PLANE-REF, elset=PLANE\n*Element, type=MASS, elset=PM\n1005, 1005\n*Mass, elset=PM\n1000.\n*Surface, name=FLOOR, type=ELEMENT\nPLANE, SPOS\n*Surface, name=BOTTOM, type=NODE\nZ0\n*Surface Interaction, name=ROUGH\n*Friction\n0.3\n*Surface Behavior, pressure-overclosure=HARD\n*Contact Pair, interaction=ROUGH, cpset=SLIDE\nBOTTOM, FLOOR\n*Solid Section, elset=ALL, material=SOFT\n*Material, name=SOFT\n*Density\n7800.\n*Elastic\n2.1e11, 0.3\n*Plastic\n2e3, 0.\n3e3, 0.01\n*Nset, nset=BLOCK, generate\n1, 18, 1\n*Initial Conditions, type=VELOCITY\nBLOCK, 1, 1.0\n*Step\n*Dynamic, Explicit\n, 0.02\n*Boundary\nPLANE-REF, ENCASTRE\n*Dload\nALL, GRAV, 9.81, 0., 0., -1.\n*Output, history, frequency=7\n*Node Output, nset=BLOCK, reduce=MEAN\nU1, V1\n*Element Output, elset=ALL, reduce=MAX\nPEEQ, MISES\n*Contact Output, cpset=SLIDE\nCFN, CFS\n*Energy Output\n*End Step\n",
        hex_grid("C3D8R", [2, 2, 1], [0.1, 0.1, 0.05]),
    )
}

fn stop_and_resume(stop_after: u64, threads: usize) {
    stop_and_resume_deck(&deck(), stop_after, threads);
}

fn stop_and_resume_deck(text: &str, stop_after: u64, threads: usize) {
    let read = || railfe::deck::reader::read_str(text, "restart.inp").unwrap();
    let whole = out_dir(&format!("restart_whole_{stop_after}_{threads}"));
    let full = run::run(read(), &options(&whole, threads)).unwrap();
    assert!(full.aborted.is_none());
    assert!(
        stop_after < full.summary.increments,
        "stop at {stop_after} of {}",
        full.summary.increments
    );

    let first = out_dir(&format!("restart_first_{stop_after}_{threads}"));
    let control = RunControl {
        stop_after: Some(stop_after),
    };
    let part = run::run_until(read(), &options(&first, threads), control).unwrap();
    assert!(part.stopped && part.aborted.is_none());
    assert_eq!(part.state.clock.increments, stop_after);
    eprintln!("stopped in step {} of 2", part.state.clock.step + 1);
    // The restart point: written out and read back.
    let bytes = part.state.to_bytes();
    let state = State::from_bytes(&bytes).unwrap();

    let second = out_dir(&format!("restart_second_{stop_after}_{threads}"));
    let rest = run::resume(
        read(),
        state,
        &options(&second, threads),
        RunControl::default(),
    )
    .unwrap();
    assert!(!rest.stopped && rest.aborted.is_none());
    assert_eq!(rest.summary.increments, full.summary.increments);
    for file in ["history.csv", "energy.csv"] {
        let mut joined = rows(&first, file);
        joined.extend(rows(&second, file));
        let whole_rows = rows(&whole, file);
        assert_eq!(joined.len(), whole_rows.len(), "{file}: row count");
        for (i, (a, b)) in joined.iter().zip(&whole_rows).enumerate() {
            assert_eq!(a, b, "{file}: row {i} differs after a stop at {stop_after}");
        }
    }
    assert_eq!(
        rest.summary.energy_final, full.summary.energy_final,
        "final energies"
    );
}

#[test]
fn a_run_stopped_in_its_first_step_continues_to_the_same_bits() {
    stop_and_resume(37, 1);
}

#[test]
fn a_run_stopped_in_its_second_step_continues_to_the_same_bits_on_two_threads() {
    // The first step takes 6e-4 s of the 1e-3 s at about 1e-5 s per increment (105
    // increments in all): increment 80 is in the second.
    stop_and_resume(80, 2);
}

#[test]
fn a_run_stopped_at_its_first_increment_continues_to_the_same_bits() {
    stop_and_resume(0, 1);
}

#[test]
fn a_sliding_yielding_block_in_frictional_contact_continues_to_the_same_bits() {
    stop_and_resume_deck(&sliding_deck(), 1234, 1);
    stop_and_resume_deck(&sliding_deck(), 2001, 2);
}

/// Every file of the run directory that a run writes the same way each time: the
/// histories, the frames and their collection (not summary.json or the .sta: wall times).
fn result_files(dir: &Path) -> Vec<(String, Vec<u8>)> {
    let mut files: Vec<(String, Vec<u8>)> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| {
            let name = p.file_name().unwrap().to_string_lossy();
            name.ends_with(".csv") || name.ends_with(".vtu") || name.ends_with(".pvd")
        })
        .map(|p| {
            let name = p.file_name().unwrap().to_string_lossy().into_owned();
            (name, std::fs::read(&p).unwrap())
        })
        .collect();
    files.sort();
    files
}

/// `*Restart, write`: a run that stops past a restart point (as a killed one would, with
/// rows and frames written after the point) and is continued from the point in its own
/// directory ends with files byte-identical to an uninterrupted run's, on 1 and 2 threads.
#[test]
fn a_run_continued_from_its_restart_point_writes_byte_identical_files() {
    let text = deck()
        .replace(
            "*Step, name=pull\n*Dynamic, Explicit\n, 6e-4\n",
            "*Step, name=pull\n*Dynamic, Explicit\n, 6e-4\n*Restart, write, frequency=10\n\
             *Output, field, number interval=6\n*Node Output\nU, V\n*Element Output\nS, MISES, PEEQ\n",
        )
        .replace(
            "*Step, name=hold\n*Dynamic, Explicit\n, 4e-4\n",
            "*Step, name=hold\n*Dynamic, Explicit\n, 4e-4\n*Restart, write, number interval=3\n",
        )
        // A MAX column (its peak frame) and the beam drawn with its section.
        .replace(
            "*Element Output, elset=BEAM\nMISES\n",
            "*Element Output, elset=BEAM\nMISES\n*Element Output, elset=ALL, reduce=MAX\nMISES\n",
        );
    let read = || railfe::deck::reader::read_str(&text, "restart.inp").unwrap();
    let options = |dir: &Path, threads: usize| {
        let mut opts = options(dir, threads);
        opts.beam_profiles = true;
        opts
    };
    for (threads, stop) in [(1, 37), (2, 85)] {
        let whole = out_dir(&format!("restart_file_whole_{threads}"));
        let full = run::run(read(), &options(&whole, threads)).unwrap();
        assert!(full.aborted.is_none());
        assert!(
            full.summary.files.restart.is_some(),
            "restart points written"
        );

        let dir = out_dir(&format!("restart_file_cut_{threads}"));
        let control = RunControl {
            stop_after: Some(stop),
        };
        let part = run::run_until(read(), &options(&dir, threads), control).unwrap();
        assert!(part.stopped);
        let rest = run::restart(read(), &options(&dir, threads), RunControl::default()).unwrap();
        assert!(!rest.stopped && rest.aborted.is_none());
        assert_eq!(rest.summary.increments, full.summary.increments);
        let (a, b) = (result_files(&whole), result_files(&dir));
        assert_eq!(
            a.iter().map(|f| &f.0).collect::<Vec<_>>(),
            b.iter().map(|f| &f.0).collect::<Vec<_>>(),
            "the same files"
        );
        assert!(a.iter().filter(|f| f.0.ends_with(".vtu")).count() >= 6);
        for name in [
            "restart_peaks.pvd",
            "restart_peak_MISES_max_ALL.vtu",
            "restart_profiles.pvd",
            "restart_profiles_00000.vtu",
            "restart_peaks_profiles.pvd",
            "restart_peak_MISES_max_ALL_profiles.vtu",
        ] {
            assert!(a.iter().any(|f| f.0 == name), "{name} written");
        }
        for ((name, x), (_, y)) in a.iter().zip(&b) {
            assert!(
                x == y,
                "{name} differs after a restart ({threads} threads, stop at {stop})"
            );
        }
        assert_eq!(rest.summary.history, full.summary.history, "peaks");
    }
    // A point of another model is refused with the reason.
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("restart_file_cut_1");
    let other = text.replace(", 4e-4\n", ", 5e-4\n");
    let model = railfe::deck::reader::read_str(&other, "restart.inp").unwrap();
    let err = run::restart(model, &options(&dir, 1), RunControl::default())
        .err()
        .unwrap()
        .to_string();
    assert!(err.contains("another model"), "{err}");
}

/// A rigid R3D4 wheel (a cylinder of 36 facets, R 0.42 m) rolling with friction along a
/// crowned C3D8R rail top (the 3D wheel-rail pair: friction force, Hertz history, the
/// rail support of the last contact point in the State).
fn wheel_3d_deck() -> String {
    let (r, top, v) = (0.42_f64, 0.02_f64, 5.0_f64);
    let mut d = String::from("*Heading\n3D wheel\n*Node\n");
    let id = |i: usize, j: usize, k: usize| 1 + i + 5 * (j + 2 * k);
    for k in 0..=12 {
        for j in 0..=1 {
            for i in 0..=4 {
                let x = 0.008 * (i as f64 - 2.0);
                let y = j as f64 * (top - x * x / (0.3 + (0.09 - x * x).sqrt()));
                d += &format!(
                    "{}, {x:.17e}, {y:.17e}, {:.17e}\n",
                    id(i, j, k),
                    0.008 * k as f64
                );
            }
        }
    }
    d += "*Element, type=C3D8R, elset=RAIL\n";
    for k in 0..12 {
        for i in 0..4 {
            let c = [
                id(i, 0, k),
                id(i + 1, 0, k),
                id(i + 1, 1, k),
                id(i, 1, k),
                id(i, 0, k + 1),
                id(i + 1, 0, k + 1),
                id(i + 1, 1, k + 1),
                id(i, 1, k + 1),
            ];
            d += &format!(
                "{}, {}\n",
                1 + i + 4 * k,
                c.map(|n| n.to_string()).join(", ")
            );
        }
    }
    d += "*Nset, nset=BASE\n";
    for k in 0..=12 {
        d += &format!(
            "{}\n",
            (0..=4)
                .map(|i| id(i, 0, k).to_string())
                .collect::<Vec<_>>()
                .join(", ")
        );
    }
    let c = [0.0, top + r, 0.03];
    d += &format!("*Node\n900, {:.17e}, {:.17e}, {:.17e}\n", c[0], c[1], c[2]);
    for ring in 0..2 {
        for i in 0..36 {
            let a = 2.0 * std::f64::consts::PI * i as f64 / 36.0;
            d += &format!(
                "{}, {:.17e}, {:.17e}, {:.17e}\n",
                901 + ring * 36 + i,
                if ring == 0 { -0.035 } else { 0.035 },
                c[1] - r * a.cos(),
                c[2] + r * a.sin()
            );
        }
    }
    d += "*Element, type=R3D4, elset=TREAD\n";
    for i in 0..36 {
        let n = |ring: usize, k: usize| 901 + ring * 36 + k % 36;
        d += &format!(
            "{}, {}, {}, {}, {}\n",
            901 + i,
            n(0, i),
            n(0, i + 1),
            n(1, i + 1),
            n(1, i)
        );
    }
    d += &format!(
        "*Element, type=MASS, elset=WM\n1000, 900\n*Mass, elset=WM\n600.\n\
         *Element, type=ROTARYI, elset=WJ\n1001, 900\n*Rotary Inertia, elset=WJ\n53., 27., 27.\n\
         *Nset, nset=WHEEL\n900\n*Rigid Body, ref node=WHEEL, elset=TREAD\n\
         *Elset, elset=TOP, generate\n1, 48, 1\n\
         *Surface, type=ELEMENT, name=HEAD\nTOP, S5\n*Surface, type=ELEMENT, name=RIM\nTREAD, SPOS\n\
         *Solid Section, elset=RAIL, material=STIFF\n\
         *Material, name=STIFF\n*Density\n78500.\n*Elastic\n2.1e12, 0.3\n\
         *Surface Interaction, name=WRI\n*Friction\n0.3\n\
         *Surface Behavior, pressure-overclosure=HERTZ, wheel radius={r}\n\
         *Contact Pair, interaction=WRI, cpset=WR\nRIM, HEAD\n\
         *Amplitude, name=RAMP, definition=SMOOTH STEP\n0, 0, 1e-3, 1\n\
         *Boundary\nBASE, 1, 3\nWHEEL, 1, 1\nWHEEL, 5, 6\n\
         *Step\n*Dynamic, Explicit\n, 6e-3\n\
         *Boundary, type=VELOCITY, amplitude=RAMP\nWHEEL, 3, 3, {v}\nWHEEL, 4, 4, {}\n\
         *Cload, amplitude=RAMP\nWHEEL, 2, -5e4\n\
         *Output, history, frequency=11\n*Node Output, nset=WHEEL\nU2, V2, VR1\n\
         *Contact Output, cpset=WR\nCFN, CFS, CPRESS\n*Energy Output\n*End Step\n",
        v / r
    );
    d
}

#[test]
fn a_wheel_rolling_on_a_solid_rail_continues_to_the_same_bits() {
    stop_and_resume_deck(&wheel_3d_deck(), 1500, 1);
    stop_and_resume_deck(&wheel_3d_deck(), 3100, 2);
}
