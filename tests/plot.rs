//! PNG figures of railfe results (`railfe::post::plot`): files written through the real
//! history writer, decoded back here by a small PNG reader (chunk CRCs, zlib, row filters).

use railfe::output::history::CsvSeries;
use railfe::post::plot::{self, Marker};
use std::io::Read;
use std::path::{Path, PathBuf};

/// A fresh directory under the target dir: the figures stay there to be looked at.
fn out_dir(name: &str) -> PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR"))
        .join("plot")
        .join(name);
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// A decoded RGB image.
struct Png {
    width: u32,
    height: u32,
    rgb: Vec<[u8; 3]>,
}

impl Png {
    fn pixel(&self, x: u32, y: u32) -> [u8; 3] {
        self.rgb[(y * self.width + x) as usize]
    }

    /// Pixels in rows `y0..y1` darker than mid-grey (text and axes are black).
    fn dark_pixels(&self, y0: u32, y1: u32) -> usize {
        (y0..y1)
            .flat_map(|y| (0..self.width).map(move |x| (x, y)))
            .filter(|&(x, y)| self.pixel(x, y).iter().all(|&c| c < 100))
            .count()
    }
}

/// Read an 8-bit RGB or RGBA PNG, checking the signature, every chunk's CRC and the size of
/// the decompressed image data.
fn read_png(path: &Path) -> Png {
    let bytes = std::fs::read(path).unwrap();
    assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n", "PNG signature");
    let (mut at, mut idat, mut header) = (8, Vec::new(), None);
    loop {
        let len = u32::from_be_bytes(bytes[at..at + 4].try_into().unwrap()) as usize;
        let kind = &bytes[at + 4..at + 8];
        let data = &bytes[at + 8..at + 8 + len];
        let crc = u32::from_be_bytes(bytes[at + 8 + len..at + 12 + len].try_into().unwrap());
        let mut check = flate2::Crc::new();
        check.update(&bytes[at + 4..at + 8 + len]);
        assert_eq!(
            check.sum(),
            crc,
            "CRC of chunk {}",
            String::from_utf8_lossy(kind)
        );
        match kind {
            b"IHDR" => header = Some(data.to_vec()),
            b"IDAT" => idat.extend_from_slice(data),
            b"IEND" => break,
            _ => {}
        }
        at += 12 + len;
    }
    let header = header.expect("IHDR chunk");
    let width = u32::from_be_bytes(header[0..4].try_into().unwrap());
    let height = u32::from_be_bytes(header[4..8].try_into().unwrap());
    assert_eq!(header[8], 8, "bit depth");
    let bpp = match header[9] {
        2 => 3,
        6 => 4,
        other => panic!("colour type {other}"),
    };
    assert_eq!(header[12], 0, "not interlaced");
    let mut raw = Vec::new();
    flate2::read::ZlibDecoder::new(&idat[..])
        .read_to_end(&mut raw)
        .unwrap();
    let stride = width as usize * bpp;
    assert_eq!(raw.len(), height as usize * (1 + stride), "image data size");
    let mut image = vec![0u8; height as usize * stride];
    for row in 0..height as usize {
        let filter = raw[row * (1 + stride)];
        let line = &raw[row * (1 + stride) + 1..(row + 1) * (1 + stride)];
        for i in 0..stride {
            let a = if i >= bpp {
                image[row * stride + i - bpp]
            } else {
                0
            };
            let b = if row > 0 {
                image[(row - 1) * stride + i]
            } else {
                0
            };
            let c = if row > 0 && i >= bpp {
                image[(row - 1) * stride + i - bpp]
            } else {
                0
            };
            let predictor = match filter {
                0 => 0,
                1 => a,
                2 => b,
                3 => ((a as u16 + b as u16) / 2) as u8,
                4 => paeth(a, b, c),
                f => panic!("filter {f}"),
            };
            image[row * stride + i] = line[i].wrapping_add(predictor);
        }
    }
    let rgb = image.chunks(bpp).map(|p| [p[0], p[1], p[2]]).collect();
    Png { width, height, rgb }
}

fn paeth(a: u8, b: u8, c: u8) -> u8 {
    let p = a as i16 + b as i16 - c as i16;
    let (pa, pb, pc) = (
        (p - a as i16).abs(),
        (p - b as i16).abs(),
        (p - c as i16).abs(),
    );
    if pa <= pb && pa <= pc {
        a
    } else if pb <= pc {
        b
    } else {
        c
    }
}

/// Write a CSV with the solver's own writer.
fn write_csv(path: &Path, columns: &[&str], rows: impl Iterator<Item = (f64, Vec<f64>)>) {
    let names = columns.iter().map(|c| c.to_string()).collect();
    let mut csv = CsvSeries::create(path, names).unwrap();
    for (t, values) in rows {
        csv.write_row(t, &values).unwrap();
    }
    csv.flush().unwrap();
}

const HISTORY_COLUMNS: &[&str] = &["CFN:WHEEL-RAIL", "MISES:max(JOINTBAR)", "U2:N12", "U2:N13"];

/// A wheel passing a joint: a 125 kN static force with an impact, a bar stress of order
/// 100 MPa and millimetre deflections.
fn write_history(path: &Path, rows: usize) {
    let dt = 0.715 / rows as f64;
    write_csv(
        path,
        HISTORY_COLUMNS,
        (0..rows).map(|i| {
            let t = i as f64 * dt;
            let impact = if (t - 0.36).abs() < 2e-3 { 150e3 } else { 0.0 };
            let force = 125e3 + 10e3 * (200.0 * t).sin() + impact;
            let stress = 80e6 + 40e6 * (-((t - 0.36) / 0.02).powi(2)).exp();
            let u2 = -1.5e-3 * (-((t - 0.36) / 0.05).powi(2)).exp();
            (t, vec![force, stress, u2, 0.8 * u2])
        }),
    );
}

fn write_energy(path: &Path, rows: usize) {
    let columns = [
        "ALLKE", "ALLIE", "ALLSE", "ALLPD", "ALLAE", "ALLVD", "ALLFD", "ALLWK", "ETOTAL",
    ];
    write_csv(
        path,
        &columns,
        (0..rows).map(|i| {
            let t = i as f64 * 1e-3;
            let (ke, se, vd) = (5e3 * t, 2e3 * t, 1e2 * t);
            let wk = ke + se + vd;
            (
                t,
                vec![ke, se, se, 0.0, 0.0, vd, 0.0, wk, ke + se + vd - wk],
            )
        }),
    );
}

#[test]
fn plot_columns_of_one_quantity_is_one_panel_of_the_standard_size() {
    let dir = out_dir("one_panel");
    let csv = dir.join("history.csv");
    write_history(&csv, 2000);
    let png = dir.join("u2.png");
    let written = plot::plot_columns(&csv, &["U2:".to_string()], &png, "Rail deflection").unwrap();
    assert_eq!(written, png);
    let image = read_png(&png);
    assert_eq!((image.width, image.height), (plot::WIDTH, plot::HEIGHT));
    // The title is black text in the top band: its glyphs must have been rasterised.
    assert!(image.dark_pixels(0, 35) > 100, "title text drawn");
}

#[test]
fn plot_columns_of_mixed_quantities_stacks_one_panel_each() {
    let dir = out_dir("mixed");
    let csv = dir.join("history.csv");
    write_history(&csv, 500);
    let png = dir.join("all.png");
    let columns = ["CFN:WHEEL-RAIL", "MISES:", "U2"].map(String::from);
    plot::plot_columns(&csv, &columns, &png, "Joint").unwrap();
    let image = read_png(&png);
    // Three quantities (force, stress, displacement): three panels of 300 px plus the title.
    assert_eq!((image.width, image.height), (1200, 1000));
}

#[test]
fn unknown_column_names_the_available_ones() {
    let dir = out_dir("unknown");
    let csv = dir.join("history.csv");
    write_history(&csv, 10);
    let png = dir.join("none.png");
    let err = plot::plot_columns(&csv, &["RF2:N7".to_string()], &png, "t").unwrap_err();
    let message = err.to_string();
    assert!(message.contains("RF2:N7"), "{message}");
    for column in HISTORY_COLUMNS {
        assert!(message.contains(column), "{message} should list {column}");
    }
    assert!(!png.exists(), "no figure for a failed selection");
}

#[test]
fn run_figures_writes_forces_and_stress_and_energy() {
    let dir = out_dir("run_figures");
    write_history(&dir.join("history.csv"), 3000);
    write_energy(&dir.join("energy.csv"), 200);
    let written = plot::run_figures(&dir).unwrap();
    let expected = [
        dir.join("forces_and_stress.png"),
        dir.join("displacements_and_section_forces.png"),
        dir.join("energy.png"),
    ];
    assert_eq!(written, expected);
    for png in &expected {
        let image = read_png(png);
        // The displacement figure has one panel (the history's two U2 columns).
        let height = if png.ends_with("displacements_and_section_forces.png") {
            plot::figure_height(1)
        } else {
            plot::HEIGHT
        };
        assert_eq!((image.width, image.height), (plot::WIDTH, height));
        assert!(
            image.dark_pixels(0, 35) > 100,
            "title text in {}",
            png.display()
        );
    }
}

/// A joint run's displacements and bolt forces: one panel each in mm and kN, at most
/// STRUCTURE_COLUMNS columns a panel with the rest named in the caption; a body's travel
/// (beyond TRAVEL = 50 mm: 16.7 m/s x 4.9 ms = 82 mm here), rotations, velocities and
/// energies are not drawn there.
#[test]
fn a_joint_run_draws_its_displacements_and_section_forces() {
    let dir = out_dir("structure_figure");
    let mut columns = vec![
        "CFN:WR-1".to_string(),
        "UR3:N9".to_string(),
        "V2:N9".to_string(),
        "U3:N9".to_string(),
    ];
    columns.extend((0..12).map(|i| format!("U2:N{}", 100 + i)));
    columns.extend(["SF1:E1", "SF1:E2"].map(String::from));
    let names: Vec<&str> = columns.iter().map(String::as_str).collect();
    write_csv(
        &dir.join("history.csv"),
        &names,
        (0..50).map(|i| {
            let t = i as f64 * 1e-4;
            // U3:N9 is the wheel's travel along the rail: 16.7 m/s.
            let mut row = vec![1.2e5, 1e-4, 0.1, 16.7 * t];
            row.extend((0..12).map(|k| -1e-4 * (k + i) as f64));
            row.extend([198.9e3, 199.1e3]);
            (t, row)
        }),
    );
    write_energy(&dir.join("energy.csv"), 50);
    let specs = railfe::post::figures::run_figure_specs(&dir, None).unwrap();
    let (png, figure) = specs
        .iter()
        .find(|(p, _)| p.ends_with("displacements_and_section_forces.png"))
        .expect("a displacement figure");
    assert!(
        figure.title.starts_with("Displacements and section forces"),
        "{}",
        figure.title
    );
    let [u, sf] = &figure.panels[..] else {
        panic!("two panels expected: {:?}", figure.panels.len())
    };
    assert_eq!(u.series.len(), railfe::post::figures::STRUCTURE_COLUMNS);
    assert!(u.caption.contains("first 10 of 12"), "{}", u.caption);
    assert!(
        u.caption.contains("travel not drawn: U3:N9"),
        "{}",
        u.caption
    );
    assert!(u.y_label.contains("mm") && sf.y_label.contains("kN"));
    assert_eq!(sf.series.len(), 2);
    // U2:N100 at the last row: -1e-4 x 49 m = -4.9 mm; the bolt 198.9 kN.
    assert!((u.series[0].1.last().unwrap().1 + 4.9).abs() < 1e-9);
    assert!((sf.series[0].1[0].1 - 198.9).abs() < 1e-9);
    plot::draw(png, figure).unwrap();
    assert_eq!(read_png(png).height, plot::figure_height(2));
}

#[test]
fn run_figures_without_forces_or_stress_plots_the_first_columns() {
    let dir = out_dir("run_figures_fallback");
    write_csv(
        &dir.join("history.csv"),
        &["U2:N5", "A2:N5", "ALLKE"],
        (0..100).map(|i| (i as f64 * 1e-4, vec![-1e-4 * i as f64, 3.0, 1.0])),
    );
    write_energy(&dir.join("energy.csv"), 50);
    let written = plot::run_figures(&dir).unwrap();
    let names: Vec<_> = written.iter().map(|p| p.file_name().unwrap()).collect();
    assert_eq!(names, ["history.png", "energy.png"]);
    assert_eq!(read_png(&written[0]).height, plot::HEIGHT);
}

#[test]
fn plot_series_with_markers_writes_the_figure() {
    let dir = out_dir("series");
    let png = dir.join("envelope.png");
    let series: Vec<(String, Vec<(f64, f64)>)> = [60.0, 120.0]
        .iter()
        .map(|&speed| {
            let points = (0..241).map(|i| {
                let x = i as f64 * 0.1;
                (x, speed * 0.01 * (-((x - 12.0) / 2.0).powi(2)).exp())
            });
            (format!("{speed} km/h"), points.collect())
        })
        .collect();
    let markers = [Marker {
        label: "P1".to_string(),
        x: 12.0,
        y: 1.2,
    }];
    plot::plot_series_with_markers(
        &png,
        "Envelope",
        "x (m)",
        "max |U2| (mm)",
        &series,
        &markers,
    )
    .unwrap();
    let image = read_png(&png);
    assert_eq!((image.width, image.height), (plot::WIDTH, plot::HEIGHT));
}

/// Timing of the figures of a 100 000-row run (`cargo test --test plot -- --ignored
/// --nocapture`); not a pass/fail check.
#[test]
#[ignore]
fn run_figures_of_100k_rows_timing() {
    let dir = out_dir("run_100k");
    write_history(&dir.join("history.csv"), 100_000);
    write_energy(&dir.join("energy.csv"), 100_000);
    let start = std::time::Instant::now();
    let history = railfe::post::history::History::read(&dir.join("history.csv")).unwrap();
    let read = start.elapsed();
    assert_eq!(history.time.len(), 100_000);
    let start = std::time::Instant::now();
    plot::run_figures(&dir).unwrap();
    println!(
        "read 100k x 4 history: {:?}; run_figures (both CSVs of 100k rows, two PNGs): {:?}",
        read,
        start.elapsed()
    );
}

/// The impact of the synthetic history of `write_history` as `run_impact` would frame it: the
/// wheel at the joint at 0.358 s, P0 125 kN, P1 at the 2 ms impact, P2 and the largest
/// low-pass force later.
fn impact() -> railfe::post::run_impact::RunImpact {
    use railfe::post::passage::JointPassage;
    use railfe::post::run_impact::{ColumnImpact, RunImpact};
    let passage = JointPassage {
        joint_x: 12.0,
        wheel: "U1:N4106".into(),
        arrival: 0.358,
        speed: 33.33,
    };
    let column = ColumnImpact {
        p0: 125e3,
        p0_window: Some((0.305, 0.355)),
        p0_drift: 0.001,
        p1: 285e3,
        t1: 0.359,
        p1_factor: 2.28,
        p2: 134e3,
        t2: 0.366,
        p2_factor: 1.07,
        p2_max: 135e3,
        t2_max: 0.38,
        burst: (0.358, 0.362),
        burst_crests: 1,
        shocks_end: 0.4,
        search_start: 0.355,
        search_end: Some(0.361),
        cutoff: 200.0,
        passage: Some(passage.clone()),
        running_step: Some("run".into()),
    };
    RunImpact {
        passage: Some(passage),
        columns: [("CFN:WHEEL-RAIL".to_string(), column)].into(),
    }
}

#[test]
fn forces_and_stress_are_framed_by_the_joint_passage_and_say_what_they_plot() {
    use railfe::post::figures::run_figure_specs;
    let dir = out_dir("framed");
    write_history(&dir.join("history.csv"), 3000);
    write_energy(&dir.join("energy.csv"), 200);
    let impact = impact();
    let specs = run_figure_specs(&dir, Some(&impact)).unwrap();
    let (png, figure) = &specs[0];
    assert_eq!(png, &dir.join("forces_and_stress.png"));
    assert_eq!(
        figure.title,
        "Wheel-rail contact force and von Mises stress in JOINTBAR — framed"
    );
    // Whole record, near the joint, stress: three panels on the time after the arrival, ms.
    assert_eq!(figure.panels.len(), 3);
    for panel in &figure.panels {
        assert_eq!(
            panel.x_label,
            "Time after the first wheel reaches the joint at x = 12.000 m (ms)"
        );
        assert_eq!(panel.vlines.len(), 1);
        assert_eq!(panel.vlines[0].at, 0.0);
    }
    let [whole, near, stress] = [&figure.panels[0], &figure.panels[1], &figure.panels[2]];
    assert_eq!(whole.caption, "Wheel-rail contact force, whole record");
    assert_eq!(whole.y_label, "Force (kN)");
    // The record starts 358 ms before the arrival; the first point is there, in ms.
    assert_eq!(whole.series[0].0, "CFN:WHEEL-RAIL");
    assert!((whole.series[0].1[0].0 + 358.0).abs() < 1e-9);
    for panel in [whole, near] {
        assert_eq!(panel.hlines.len(), 1);
        assert_eq!(panel.hlines[0].at, 125.0);
        assert_eq!(panel.hlines[0].label, "P0 = 125.0 kN");
    }
    // The peaks are marked where they can be told apart: near the joint.
    assert!(whole.markers.is_empty());
    let labels: Vec<&str> = near.markers.iter().map(|m| m.label.as_str()).collect();
    assert_eq!(labels, ["P1", "P2", "largest low-pass"]);
    // P1 at t1 - arrival = 1 ms, 285 kN; P2 at 8 ms, 134 kN.
    assert!((near.markers[0].x - 1.0).abs() < 1e-9 && near.markers[0].y == 285.0);
    assert!((near.markers[1].x - 8.0).abs() < 1e-9 && near.markers[1].y == 134.0);
    // Near the joint: 10 ms before the search start to 10 ms after the largest low-pass
    // force, the raw force and its low-pass.
    let (a, b) = near.x_range.unwrap();
    assert!(
        (a + 13.0).abs() < 1e-9 && (b - 32.0).abs() < 1e-9,
        "{a} {b}"
    );
    let names: Vec<&str> = near.series.iter().map(|s| s.0.as_str()).collect();
    assert_eq!(
        names,
        [
            "CFN:WHEEL-RAIL",
            "CFN:WHEEL-RAIL, 200 Hz low-pass (first burst bridged)"
        ]
    );
    assert!(near.series[1].1.iter().all(|p| p.0 >= a && p.0 <= b));
    // The stress panel says it plots the largest value in each element set.
    assert_eq!(
        stress.caption,
        "von Mises stress: the largest in each element set"
    );
    assert_eq!(stress.y_label, "von Mises (MPa)");
    assert_eq!(stress.series[0].0, "MISES:max(JOINTBAR)");
    // Drawn, the figure is three panels high.
    let written = railfe::post::figures::run_figures_with(&dir, Some(&impact)).unwrap();
    assert_eq!(read_png(&written[0]).height, plot::figure_height(3));
}

#[test]
fn a_run_without_a_joint_bar_or_a_wheel_is_not_titled_as_one() {
    // inputs/hex_bar_impact.inp writes MISES:max(BAR) and no contact force.
    let dir = out_dir("hex_bar");
    write_csv(
        &dir.join("history.csv"),
        &["U3:N1013", "MISES:max(BAR)"],
        (0..100).map(|i| (i as f64 * 4e-6, vec![1e-6 * i as f64, 1e6 * i as f64])),
    );
    write_energy(&dir.join("energy.csv"), 50);
    let specs = railfe::post::figures::run_figure_specs(&dir, None).unwrap();
    let figure = &specs[0].1;
    assert_eq!(figure.title, "von Mises stress in BAR — hex_bar");
    assert!(!figure.title.to_lowercase().contains("joint"));
    assert!(!figure.title.to_lowercase().contains("wheel"));
    assert_eq!(figure.panels.len(), 1);
    assert_eq!(figure.panels[0].x_label, "Time (s)");
    assert!(figure.panels[0].vlines.is_empty() && figure.panels[0].markers.is_empty());
    // A contact force that is not a wheel's is not called wheel-rail.
    write_csv(
        &dir.join("history.csv"),
        &["CFN:PLATEN", "MISES:E5"],
        (0..100).map(|i| (i as f64 * 4e-6, vec![1e3 * i as f64, 1e6])),
    );
    let specs = railfe::post::figures::run_figure_specs(&dir, None).unwrap();
    assert_eq!(
        specs[0].1.title,
        "Contact normal force and von Mises stress — hex_bar"
    );
    assert_eq!(
        specs[0].1.panels[0].caption,
        "Contact normal force, whole record"
    );
    assert_eq!(specs[0].1.panels[1].caption, "von Mises stress");
}

#[test]
fn energy_figure_puts_the_deformable_energies_on_their_own_axis() {
    let dir = out_dir("energy_panels");
    let columns = [
        "ALLKE", "ALLIE", "ALLSE", "ALLPD", "ALLAE", "ALLVD", "ALLFD", "ALLWK", "ETOTAL",
    ];
    // A 35 MJ vehicle, a track storing up to 148 J, ETOTAL jumping by 5 J at 0.29 s.
    write_csv(
        &dir.join("energy.csv"),
        &columns,
        (0..400).map(|i| {
            let t = i as f64 * 1e-3;
            let se = 71.0 + 77.0 * (-((t - 0.3) / 0.01).powi(2)).exp();
            let (vd, fd) = (100.0 * t, 20.0 * t);
            let etotal = if t >= 0.29 { 5.0 } else { 0.0 };
            let ke = 34.85e6;
            (
                t,
                vec![
                    ke,
                    se,
                    se,
                    0.0,
                    0.0,
                    vd,
                    fd,
                    ke + se + vd + fd - etotal,
                    etotal,
                ],
            )
        }),
    );
    let specs = railfe::post::figures::run_figure_specs(&dir, None).unwrap();
    let (png, figure) = specs.last().unwrap();
    assert_eq!(png, &dir.join("energy.png"));
    assert_eq!(
        figure.title,
        "Energies — energy_panels (zero: ALLPD, ALLAE)"
    );
    let names = |p: usize| -> Vec<&str> {
        figure.panels[p]
            .series
            .iter()
            .map(|s| s.0.as_str())
            .collect()
    };
    assert_eq!(
        names(0),
        [
            "ALLSE",
            "ALLVD",
            "ALLFD",
            "ETOTAL drift (ETOTAL - ETOTAL(0))"
        ]
    );
    assert!(figure.panels[0].caption.starts_with("Deformable bodies"));
    assert_eq!(figure.panels[0].y_label, "Energy (J)");
    assert_eq!(names(1), ["ALLKE", "ALLWK"]);
    assert_eq!(figure.panels[1].y_label, "Energy (MJ)");
    assert!(figure.panels[1]
        .caption
        .starts_with("Kinetic energy and external work"));
    // The drift series is ETOTAL less its first value, in J: 0 before the jump, 5 after.
    let drift = &figure.panels[0].series[3].1;
    assert_eq!(drift.first().unwrap().1, 0.0);
    assert_eq!(drift.last().unwrap().1, 5.0);
}

#[test]
fn envelope_figure_has_one_quantity_per_axis() {
    use railfe::post::envelope::EnvelopePoint;
    let points: Vec<EnvelopePoint> = (0..5)
        .map(|i| EnvelopePoint {
            node: format!("N{i}"),
            x: i as f64,
            max_abs_u2: 1e-3 * i as f64,
            max_abs_a2: 10.0 * i as f64,
        })
        .collect();
    let figure = railfe::post::cli::envelope_figure("TRACK-TOP", &points, Some(0.12));
    let labels: Vec<&str> = figure.panels.iter().map(|p| p.y_label.as_str()).collect();
    assert_eq!(labels, ["max |U2| (mm)", "max |A2| (m/s²)"]);
    assert!(figure.panels.iter().all(|p| p.series.len() == 1));
    assert_eq!(
        figure.panels[0].caption,
        "node set TRACK-TOP, largest from t = 0.12 s on"
    );
    assert_eq!(figure.panels[0].series[0].1[2], (2.0, 2.0));
    assert_eq!(figure.panels[1].series[0].1[2], (2.0, 20.0));
}
