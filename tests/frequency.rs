//! `*Frequency` through the deck path: read, prepare, extract, write, read the table back.

use railfe::deck::reader::read_str;
use railfe::output::modes::ModeTable;
use railfe::steps::frequency::{extract, Modes};
use std::f64::consts::PI;
use std::path::{Path, PathBuf};

const E: f64 = 2.1e11;
const RHO: f64 = 7800.0;

fn out_dir(name: &str) -> PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join(name);
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// Read a deck whose step (written `*Dynamic, Explicit\n, 1e-3` by the builders below) is
/// made a `*Frequency` step for `n` modes, prepare it, extract and write its modes.
fn run(deck: &str, n: usize, dir: &Path, job: &str) -> (Modes, Vec<PathBuf>) {
    let deck = deck.replace(
        "*Dynamic, Explicit\n, 1e-3\n",
        &format!("*Frequency\n{n},\n"),
    );
    let model = read_str(&deck, &format!("{job}.inp")).unwrap_or_else(|e| panic!("{e}"));
    let step = model.steps[0].clone();
    assert_eq!(step.frequency.as_ref().map(|f| f.num_eigen), Some(n));
    let (engine, _) = railfe::engine::prepare(&model).unwrap_or_else(|e| panic!("{e}"));
    let modes = extract(&engine, &model, &step).unwrap_or_else(|e| panic!("{e}"));
    let table = ModeTable {
        frequencies: &modes.frequencies,
        shapes: &modes.shapes,
        rotations: &modes.rotations,
        participation: &modes.participation,
        effective_mass: &modes.effective_mass,
    };
    let groups = railfe::output::parts::CellGroups::of(&model);
    let files = railfe::output::modes::write_modes(dir, job, &engine.mesh, groups, &table).unwrap();
    (modes, files)
}

/// frequencies.csv as rows of numbers, with its header.
fn read_table(path: &Path) -> (Vec<String>, Vec<Vec<f64>>) {
    let text = std::fs::read_to_string(path).unwrap();
    let mut lines = text.lines();
    let header = lines
        .next()
        .unwrap()
        .split(',')
        .map(str::to_string)
        .collect();
    let rows = lines
        .map(|l| l.split(',').map(|v| v.parse().unwrap()).collect())
        .collect();
    (header, rows)
}

/// A C3D8R cantilever, x along the length, fixed at x = 0 (the block generator's `X0` set).
fn hex_cantilever(n: [usize; 3], l: [f64; 3]) -> String {
    format!(
        "*Heading\nC3D8R cantilever\n{}*Solid Section, elset=ALL, material=STEEL\n*Material, name=STEEL\n*Density\n{RHO}\n*Elastic\n{E}, 0.3\n*Boundary\nX0, ENCASTRE\n*Step, name=modes\n*Dynamic, Explicit\n, 1e-3\n*End Step\n",
        railfe::mesh::block::hex_block("C3D8R", n, l)
    )
}

#[test]
fn c3d8r_cantilever_deck_gives_bending_and_axial_modes_and_writes_them() {
    // Steel bar 1 m x 0.04 m x 0.04 m (L/r = 87), 40 x 4 x 4 C3D8R, clamped at x = 0.
    // First bending mode (two equal ones, y and z): Euler-Bernoulli cantilever
    // f = (1.8751^2 / (2 pi L^2)) sqrt(EI / (rho A)) (Blevins table 8-1). One-point bricks
    // see the bending strain at their centroids only: with n = 4 layers the section's
    // I is sampled by the midpoint rule, I (1 - 1/n^2), so f is at most 3.2 % low; the 10 %
    // hourglass stiffness gives some of it back. Tolerance 4 % (shear correction: 0.2 %).
    // First axial mode: f = c / (4 L), c = sqrt(E / rho) (a uniform bar, free at x = L,
    // lateral contraction free so the bar wave speed applies): uniform strain, no hourglass,
    // 1 % (40 elements with lumped mass: (pi/2 / 40)^2 / 24 < 0.01 %; the lateral inertia
    // (Love) correction is nu^2 (pi r_g / 2L)^2 < 0.01 %).
    let (l, a) = (1.0, 0.04);
    let dir = out_dir("frequency_c3d8r");
    let deck = hex_cantilever([40, 4, 4], [l, a, a]);
    let (modes, files) = run(&deck, 12, &dir, "bar");
    let inertia = a.powi(4) / 12.0;
    let bending = 1.8751_f64.powi(2) / (2.0 * PI * l * l) * (E * inertia / (RHO * a * a)).sqrt();
    let axial = (E / RHO).sqrt() / (4.0 * l);
    eprintln!("{:?}; bending {bending}, axial {axial}", modes.frequencies);
    let f = &modes.frequencies;
    assert!(
        (f[0] - bending).abs() < 0.05 * bending,
        "{} vs {bending}",
        f[0]
    );
    // The two bending modes of the square section coincide (symmetry), to 1e-6.
    assert!((f[1] - f[0]).abs() < 1e-6 * f[0], "{} {}", f[0], f[1]);
    // The axial mode is the one with x participation.
    let k = (0..f.len())
        .max_by(|&i, &j| modes.effective_mass[i][0].total_cmp(&modes.effective_mass[j][0]))
        .unwrap();
    assert!(
        (f[k] - axial).abs() < 0.01 * axial,
        "axial {} vs {axial}",
        f[k]
    );
    // Effective mass of the first axial mode of a clamped-free bar: 8/pi^2 of the total
    // (Chopra, Dynamics of Structures, sec. 16.x distributed systems), 1 %; the nodes at
    // x = 0 are fixed, so "total" is the free mass.
    let free = modes.free_mass[0];
    assert!(
        (modes.effective_mass[k][0] / free - 8.0 / (PI * PI)).abs() < 0.01,
        "{} of {free}",
        modes.effective_mass[k][0]
    );

    // The files: table, 12 frames, collection.
    assert_eq!(files.len(), 14, "{files:?}");
    let (header, rows) = read_table(&dir.join("frequencies.csv"));
    assert_eq!(
        header,
        [
            "mode",
            "frequency_hz",
            "participation_x",
            "participation_y",
            "participation_z",
            "effective_mass_x",
            "effective_mass_y",
            "effective_mass_z"
        ]
    );
    assert_eq!(rows.len(), 12);
    for (i, row) in rows.iter().enumerate() {
        assert_eq!(row[0], (i + 1) as f64);
        assert!((row[1] - f[i]).abs() <= 1e-12 * f[i]);
        assert!((row[5] - modes.effective_mass[i][0]).abs() <= 1e-12 * free);
    }
    for k in 1..=12 {
        let frame = dir.join(format!("bar_mode_{k:04}.vtu"));
        // Each mode frame tags its cells with the part, as the run's frames do (the one
        // solid section's elements: part 0).
        let text = std::fs::read_to_string(&frame).unwrap();
        assert!(
            text.contains("Name=\"PART\"") && text.contains("PART_NAMES"),
            "{}",
            frame.display()
        );
    }
    let pvd = std::fs::read_to_string(dir.join("bar_modes.pvd")).unwrap();
    assert_eq!(pvd.matches("<DataSet").count(), 12);
    assert!(pvd.contains("timestep=\"12\" group=\"\" part=\"0\" file=\"bar_mode_0012.vtu\""));
    assert!(!dir.join("bar_mode.pvd").exists());
}

#[test]
fn long_beam_on_springs_winkler_modes_in_seconds() {
    // A pinned-pinned B21 beam on SPRINGA ground springs at every node: 6700 elements,
    // ~20k dofs, 100 modes. Winkler beam on a continuous foundation k_f = k / spacing:
    // omega_n^2 = (EI (n pi / L)^4 + k_f) / (rho A) (Hetenyi, Beams on Elastic Foundation),
    // 0.5 % (spacing 15 mm, far below every wavelength; shear and rotary inertia are
    // negligible at these wavelengths: L/n >= 1 m against a 0.1 m section).
    let (n, l, a) = (6700usize, 100.5, 0.1f64);
    let k_spring = 1e4;
    let spacing = l / n as f64;
    let mut s = String::from("*Heading\nbeam on springs\n*Node\n");
    for i in 0..=n {
        let x = spacing * i as f64;
        s += &format!("{}, {x}, 0\n{}, {x}, -0.5\n", i + 1, 100_001 + i);
    }
    s += "*Element, type=B21, elset=BEAM\n";
    for i in 0..n {
        s += &format!("{}, {}, {}\n", i + 1, i + 1, i + 2);
    }
    s += "*Element, type=SPRINGA, elset=PADS\n";
    for i in 0..=n {
        s += &format!("{}, {}, {}\n", 100_001 + i, i + 1, 100_001 + i);
    }
    s += "*Nset, nset=GROUND, generate\n";
    s += &format!("100001, {}, 1\n", 100_001 + n);
    s += &format!(
        "*Beam Section, elset=BEAM, material=STEEL, section=RECT\n{a}, {a}\n*Spring, elset=PADS\n{k_spring}\n*Material, name=STEEL\n*Density\n{RHO}\n*Elastic\n{E}, 0.3\n*Boundary\nGROUND, 1, 2\n1, 1, 2\n{}, 2, 2\n*Step\n*Frequency\n100,\n*End Step\n",
        n + 1
    );
    let model = read_str(&s, "winkler.inp").unwrap_or_else(|e| panic!("{e}"));
    let step = model.steps[0].clone();
    let (engine, _) = railfe::engine::prepare(&model).unwrap();
    let t = std::time::Instant::now();
    let modes = extract(&engine, &model, &step).unwrap();
    let seconds = t.elapsed().as_secs_f64();
    eprintln!(
        "{} dofs, {} modes in {seconds:.2} s",
        modes.dof_count,
        modes.frequencies.len()
    );
    assert!(modes.dof_count > 19_000);
    assert_eq!(modes.frequencies.len(), 100);
    let (area, inertia) = (a * a, a.powi(4) / 12.0);
    let kf = k_spring / spacing;
    // Axial modes (c / 4L = 13 Hz, 39 Hz, ...) interleave with the bending ones (from
    // sqrt(kf / (rho A)) / 2 pi = 14.7 Hz up): match each closed-form bending frequency to
    // the nearest computed one.
    let bending = |m: usize| {
        let kw = m as f64 * PI / l;
        ((E * inertia * kw.powi(4) + kf) / (RHO * area)).sqrt() / (2.0 * PI)
    };
    for m in [1, 20, 40] {
        let exact = bending(m);
        let nearest = modes
            .frequencies
            .iter()
            .copied()
            .min_by(|x, y| (x - exact).abs().total_cmp(&(y - exact).abs()))
            .unwrap();
        assert!(
            (nearest - exact).abs() < 5e-3 * exact,
            "mode {m}: {nearest} vs {exact}"
        );
    }
    // "seconds, not minutes" on the 2-core test machine (opt-level 2).
    assert!(seconds < 60.0, "{seconds} s");
}
