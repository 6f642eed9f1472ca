//! The figures every run writes next to its CSVs, built as [`Figure`]s (so tests can read
//! what is drawn) and drawn by `post::plot`:
//! - `forces_and_stress.png` when the history has contact forces (`CFN:`) or von Mises
//!   stresses (`MISES:`): the forces over the whole record, the forces near the joint with
//!   their 200 Hz low-pass, and the stresses, one panel each. With the impact of the run
//!   (`post::run_impact`), the time axis is the time after the first wheel reaches the joint,
//!   in ms, with a vertical line there, a horizontal line at P0 and markers at P1, P2 and the
//!   largest low-pass force; without it, the time from the job start, in s. Titles and labels
//!   say what the run contains: "wheel-rail" only for wheel contact columns, the element set of
//!   each reduced stress column (`MISES:max(JOINTBAR)` is the largest von Mises stress in the
//!   set JOINTBAR);
//! - with it, `displacements_and_section_forces.png` when the history also has displacements
//!   (`U1:`..`U3:`) or beam section forces (`SF1:`.., the bolts of a joint): one panel each, in
//!   mm and kN, on the same time axis with the arrival line (at most
//!   [`STRUCTURE_COLUMNS`] columns a panel, the caption says how many were left out;
//!   displacements beyond [`TRAVEL`] are a body's travel, the wheel's or the bogie's, and are
//!   left out, so the track's millimetres stay readable);
//! - otherwise `history.png` with the first few non-energy columns;
//! - `energy.png`: the deformable bodies' energies (ALLSE, ALLPD, ALLAE, ALLVD, ALLFD and the
//!   ETOTAL drift, in J) in one panel, and the kinetic energy and external work (ALLKE, ALLWK,
//!   dominated by rigid-body motion: 35 MJ for the default bogie) in their own; ALLIE is their
//!   sum ALLSE + ALLPD + ALLAE and is not drawn again. Columns that stay zero are left out and
//!   named in the title.

use super::history::History;
use super::impact::bridged_low_pass;
use super::plot::{self, Figure, Legend, Marker, Panel, Quantity, RefLine};
use super::run_impact::{ColumnImpact, RunImpact};
use crate::error::Error;
use crate::output::summary::read_summary;
use std::path::{Path, PathBuf};

/// At most this many columns in the fallback history figure of a run.
const RUN_FIGURE_COLUMNS: usize = 4;
/// At most this many columns in a panel of the displacement and section force figure.
pub const STRUCTURE_COLUMNS: usize = 10;
/// A displacement column whose largest magnitude passes this (m) is a body's travel, not a
/// deflection of the track or the joint, and is left out of the displacement panel.
pub const TRAVEL: f64 = 0.05;
/// The near-joint panel shows from this long before the search start, s.
const NEAR_BEFORE: f64 = 0.01;
/// ... to this long after the later of P2 and the largest low-pass force, s.
const NEAR_AFTER: f64 = 0.01;

/// Write the run figures of `run_dir` with the impact summary.json holds (if any).
pub fn run_figures(run_dir: &Path) -> Result<Vec<PathBuf>, Error> {
    let impact = read_summary(&run_dir.join("summary.json"))
        .ok()
        .and_then(|f| RunImpact::from_columns(f.impact));
    run_figures_with(run_dir, impact.as_ref())
}

/// Write the run figures of `run_dir` framed by `impact`. Returns the paths written.
pub fn run_figures_with(run_dir: &Path, impact: Option<&RunImpact>) -> Result<Vec<PathBuf>, Error> {
    run_figure_specs(run_dir, impact)?
        .iter()
        .map(|(png, figure)| plot::draw(png, figure))
        .collect()
}

/// The run figures of `run_dir` and where each goes, without drawing them.
pub fn run_figure_specs(
    run_dir: &Path,
    impact: Option<&RunImpact>,
) -> Result<Vec<(PathBuf, Figure)>, Error> {
    let run_name = run_dir
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    let mut specs = Vec::new();
    let history_csv = run_dir.join("history.csv");
    if history_csv.exists() {
        let history = History::read(&history_csv)?;
        if let Some(spec) = history_figure(&history, run_dir, &run_name, impact)? {
            let joint_run = spec.0.ends_with("forces_and_stress.png");
            specs.push(spec);
            if joint_run {
                specs.extend(structure_figure(&history, run_dir, &run_name, impact));
            }
        }
    }
    let energy = History::read(&run_dir.join("energy.csv"))?;
    specs.push((
        run_dir.join("energy.png"),
        energy_figure(&energy, &run_name),
    ));
    Ok(specs)
}

/// The time axis of a run's figures: after the arrival in ms, or from the start in s.
struct TimeAxis {
    zero: Option<f64>,
    label: String,
}

impl TimeAxis {
    fn of(impact: Option<&RunImpact>) -> TimeAxis {
        match impact.and_then(|i| i.passage.as_ref()) {
            Some(p) => TimeAxis {
                zero: Some(p.arrival),
                label: format!(
                    "Time after the first wheel reaches the joint at x = {:.3} m (ms)",
                    p.joint_x
                ),
            },
            None => TimeAxis {
                zero: None,
                label: "Time (s)".to_string(),
            },
        }
    }

    fn x(&self, t: f64) -> f64 {
        match self.zero {
            Some(z) => 1e3 * (t - z),
            None => t,
        }
    }

    /// The vertical line at the arrival, if there is one.
    fn arrival_line(&self) -> Vec<RefLine> {
        self.zero
            .map(|_| RefLine {
                label: "wheel at joint".to_string(),
                at: 0.0,
            })
            .into_iter()
            .collect()
    }
}

fn columns_with_key(history: &History, key: &str) -> Vec<usize> {
    let prefix = format!("{key}:");
    (0..history.columns.len())
        .filter(|&c| history.columns[c].starts_with(&prefix))
        .collect()
}

fn is_wheel_column(name: &str) -> bool {
    name.to_ascii_uppercase().contains("WHEEL")
}

/// The element set of a reduced column (`MISES:max(JOINTBAR)` -> `JOINTBAR`).
fn reduced_set(name: &str) -> Option<&str> {
    let inner = name.split_once('(')?.1.strip_suffix(')')?;
    Some(inner)
}

fn history_figure(
    history: &History,
    run_dir: &Path,
    run_name: &str,
    impact: Option<&RunImpact>,
) -> Result<Option<(PathBuf, Figure)>, Error> {
    let (forces, stresses) = (
        columns_with_key(history, "CFN"),
        columns_with_key(history, "MISES"),
    );
    if forces.is_empty() && stresses.is_empty() {
        return Ok(fallback_figure(history, run_dir, run_name));
    }
    let axis = TimeAxis::of(impact);
    let mut panels = Vec::new();
    let mut title = Vec::new();
    if !forces.is_empty() {
        let wheel = forces.iter().all(|&c| is_wheel_column(&history.columns[c]));
        let what = if wheel {
            "Wheel-rail contact force"
        } else {
            "Contact normal force"
        };
        title.push(what.to_string());
        let mut panel = force_panel(history, &forces, &axis);
        panel.caption = format!("{what}, whole record");
        panel.vlines = axis.arrival_line();
        if let Some(impact) = impact {
            panel.hlines = p0_lines(impact);
            panels.push(panel);
            if let Some(near) = near_joint_panel(history, &forces, what, impact, &axis)? {
                panels.push(near);
            }
        } else {
            panels.push(panel);
        }
    }
    if !stresses.is_empty() {
        let sets: Vec<&str> = stresses
            .iter()
            .filter_map(|&c| reduced_set(&history.columns[c]))
            .collect();
        let all_reduced = sets.len() == stresses.len();
        title.push(if sets.is_empty() {
            "von Mises stress".to_string()
        } else {
            format!("von Mises stress in {}", sets.join(", "))
        });
        let mut panel = Panel::of_columns_against(
            history,
            &stresses,
            Some("von Mises"),
            Some((1e6, "MPa")),
            &axis.label,
            &|t| axis.x(t),
        );
        panel.caption = if all_reduced {
            "von Mises stress: the largest in each element set".to_string()
        } else {
            "von Mises stress".to_string()
        };
        panel.vlines = axis.arrival_line();
        panels.push(panel);
    }
    let figure = Figure {
        title: format!("{} — {run_name}", title.join(" and ")),
        panels,
    };
    Ok(Some((run_dir.join("forces_and_stress.png"), figure)))
}

/// Displacements and section forces of a joint run (see the module doc), or None when the
/// history has neither.
fn structure_figure(
    history: &History,
    run_dir: &Path,
    run_name: &str,
    impact: Option<&RunImpact>,
) -> Option<(PathBuf, Figure)> {
    let axis = TimeAxis::of(impact);
    let translation = |c: &usize| {
        let name = &history.columns[*c];
        ["U1:", "U2:", "U3:"].iter().any(|k| name.starts_with(k))
    };
    let peak = |c: usize| {
        history.values[c]
            .iter()
            .filter(|v| v.is_finite())
            .fold(0.0_f64, |m, v| m.max(v.abs()))
    };
    let (displacements, travel): (Vec<usize>, Vec<usize>) = (0..history.columns.len())
        .filter(translation)
        .partition(|&c| peak(c) <= TRAVEL);
    let section: Vec<usize> = (0..history.columns.len())
        .filter(|&c| Quantity::of_column(&history.columns[c]) == Quantity::Force)
        .filter(|&c| history.columns[c].starts_with("SF"))
        .collect();
    let groups = [
        ("Displacement", "Displacements", (1e-3, "mm"), displacements),
        ("Section force", "Section forces", (1e3, "kN"), section),
    ];
    let mut panels = Vec::new();
    let mut title = Vec::new();
    for (label, what, unit, columns) in groups {
        if columns.is_empty() {
            continue;
        }
        let shown = &columns[..columns.len().min(STRUCTURE_COLUMNS)];
        let mut panel =
            Panel::of_columns_against(history, shown, Some(label), Some(unit), &axis.label, &|t| {
                axis.x(t)
            });
        let mut caption = what.to_string();
        if shown.len() < columns.len() {
            caption += &format!(
                ": the first {} of {} columns (all in history.csv)",
                shown.len(),
                columns.len()
            );
        }
        if label == "Displacement" && !travel.is_empty() {
            let names: Vec<&str> = travel
                .iter()
                .map(|&c| history.columns[c].as_str())
                .collect();
            caption += &format!("; travel not drawn: {}", names.join(", "));
        }
        panel.caption = caption;
        panel.vlines = axis.arrival_line();
        panels.push(panel);
        title.push(what.to_lowercase());
    }
    if panels.is_empty() {
        return None;
    }
    let mut heading = title.join(" and ");
    heading[..1].make_ascii_uppercase();
    let figure = Figure {
        title: format!("{heading} — {run_name}"),
        panels,
    };
    Some((run_dir.join("displacements_and_section_forces.png"), figure))
}

fn force_panel(history: &History, forces: &[usize], axis: &TimeAxis) -> Panel {
    Panel::of_columns_against(
        history,
        forces,
        Some("Force"),
        Some((1e3, "kN")),
        &axis.label,
        &|t| axis.x(t),
    )
}

/// The name of a peak, with the column's when the run has several wheel-rail columns.
fn peak_name(impact: &RunImpact, what: &str, column: &str) -> String {
    if impact.columns.len() > 1 {
        format!("{what} {column}")
    } else {
        what.to_string()
    }
}

/// A horizontal line at each column's P0, in kN.
fn p0_lines(impact: &RunImpact) -> Vec<RefLine> {
    impact
        .columns
        .iter()
        .map(|(name, c)| RefLine {
            label: format!("{} = {:.1} kN", peak_name(impact, "P0", name), c.p0 / 1e3),
            at: c.p0 / 1e3,
        })
        .collect()
}

/// The P1, P2 and (when elsewhere) largest low-pass markers of a column, in kN.
fn markers(c: &ColumnImpact, axis: &TimeAxis, of: &dyn Fn(&str) -> String) -> Vec<Marker> {
    let mut m = vec![
        Marker {
            label: of("P1"),
            x: axis.x(c.t1),
            y: c.p1 / 1e3,
        },
        Marker {
            label: of("P2"),
            x: axis.x(c.t2),
            y: c.p2 / 1e3,
        },
    ];
    if c.t2_max != c.t2 {
        m.push(Marker {
            label: of("largest low-pass"),
            x: axis.x(c.t2_max),
            y: c.p2_max / 1e3,
        });
    }
    m
}

/// The forces from just before the search start to just after P2 (and the largest
/// low-pass force), with the low-pass P2 is read from (`post::impact`: L', the first burst
/// bridged), on the impact's time axis.
fn near_joint_panel(
    history: &History,
    forces: &[usize],
    what: &str,
    impact: &RunImpact,
    axis: &TimeAxis,
) -> Result<Option<Panel>, Error> {
    let Some(first) = impact.columns.values().next() else {
        return Ok(None);
    };
    let from = first.search_start - NEAR_BEFORE;
    let to = impact
        .columns
        .values()
        .map(|c| c.t2.max(c.t2_max))
        .fold(first.search_start, f64::max)
        + NEAR_AFTER;
    let last = history.time.last().copied().unwrap_or(to);
    let mut panel = force_panel(history, forces, axis);
    panel.caption = format!("{what} near the joint, and the low-pass P2 is read from");
    for &c in forces {
        let name = &history.columns[c];
        if let Some(ci) = impact.columns.get(name) {
            let low = bridged_low_pass(&history.time, &history.values[c], ci.burst, ci.cutoff)?;
            let points = history
                .time
                .iter()
                .zip(&low)
                .filter(|(t, _)| **t >= from && **t <= to)
                .map(|(&t, &l)| (axis.x(t), l / 1e3))
                .collect();
            panel.series.push((
                format!("{name}, {} Hz low-pass (first burst bridged)", ci.cutoff),
                points,
            ));
            let of = |what: &str| peak_name(impact, what, name);
            panel.markers.extend(markers(ci, axis, &of));
        }
    }
    panel.hlines = p0_lines(impact);
    panel.vlines = axis.arrival_line();
    panel.x_range = Some((axis.x(from), axis.x(to.min(last))));
    panel.legend = Legend::LowerRight;
    Ok(Some(panel))
}

fn fallback_figure(history: &History, run_dir: &Path, run_name: &str) -> Option<(PathBuf, Figure)> {
    let others: Vec<usize> = (0..history.columns.len())
        .filter(|&c| Quantity::of_column(&history.columns[c]) != Quantity::Energy)
        .take(RUN_FIGURE_COLUMNS)
        .collect();
    if others.is_empty() {
        return None;
    }
    let figure = Figure {
        title: format!("History — {run_name}"),
        panels: plot::quantity_panels(history, &others),
    };
    Some((run_dir.join("history.png"), figure))
}

/// The energies of the deformable bodies, drawn on their own axis.
const DEFORMABLE: [&str; 5] = ["ALLSE", "ALLPD", "ALLAE", "ALLVD", "ALLFD"];
/// The energies rigid-body motion dominates.
const MOTION: [&str; 2] = ["ALLKE", "ALLWK"];

fn energy_figure(energy: &History, run_name: &str) -> Figure {
    let nonzero = |c: usize| energy.values[c].iter().any(|&v| v != 0.0);
    let find = |names: &[&str]| -> (Vec<usize>, Vec<usize>) {
        names
            .iter()
            .filter_map(|n| energy.columns.iter().position(|c| c == n))
            .partition(|&c| nonzero(c))
    };
    let (deformable, zero_deformable) = find(&DEFORMABLE);
    let (motion, zero_motion) = find(&MOTION);
    let mut title = format!("Energies — {run_name}");
    let zero: Vec<&str> = zero_deformable
        .iter()
        .chain(&zero_motion)
        .map(|&c| energy.columns[c].as_str())
        .collect();
    if !zero.is_empty() {
        title.push_str(&format!(" (zero: {})", zero.join(", ")));
    }
    let mut series: Vec<(String, Vec<(f64, f64)>)> = deformable
        .iter()
        .map(|&c| (energy.columns[c].clone(), energy.points(c)))
        .collect();
    if let Ok(etotal) = energy.column("ETOTAL") {
        let e0 = etotal.first().copied().unwrap_or(0.0);
        let drift = energy.time.iter().zip(etotal).map(|(&t, &e)| (t, e - e0));
        series.push((
            "ETOTAL drift (ETOTAL - ETOTAL(0))".to_string(),
            drift.collect(),
        ));
    }
    let largest = series
        .iter()
        .flat_map(|(_, p)| p.iter().map(|q| q.1.abs()))
        .fold(0.0, f64::max);
    let (size, symbol) = Quantity::Energy.display_unit(largest);
    let deformable_panel = Panel {
        caption: "Deformable bodies: strain, plastic, hourglass, viscous and friction energy, \
                  and the ETOTAL drift"
            .to_string(),
        x_label: "Time (s)".to_string(),
        y_label: format!("Energy ({symbol})"),
        series: series
            .into_iter()
            .map(|(name, points)| {
                let scaled: Vec<(f64, f64)> =
                    points.into_iter().map(|(t, v)| (t, v / size)).collect();
                (name, plot::decimate_min_max(&scaled, plot::DRAW_BUCKETS))
            })
            .collect(),
        ..Panel::default()
    };
    let mut panels = vec![deformable_panel];
    if !motion.is_empty() {
        let mut panel = Panel::of_columns(energy, &motion, Some("Energy"), None);
        panel.caption =
            "Kinetic energy and external work of all bodies, rigid ones included".to_string();
        panels.push(panel);
    }
    Figure { title, panels }
}
