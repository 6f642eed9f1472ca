//! The end of a run: `summary.json` (everything a script needs to check a run: model size,
//! steps, increments, speed, energy balance, history peaks, the files written) and the short
//! human summary printed on stdout.
//!
//! Non-finite numbers (a `dt_min` of a run with no increment, a column that never had a value)
//! are written as JSON `null`, which is what serde_json does with NaN and infinities; read
//! back ([`read_summary`]), a `null` number is NaN.
//!
//! `summary.json` as `railfe run` leaves it is a [`SummaryFile`]: the solver's [`Summary`] and,
//! beside its fields, `impact` (P0, P1, P2 per wheel-rail force column, `post::run_impact`).

use super::history::ColumnStats;
use super::{other_error, write_atomically};
use crate::error::Error;
use serde::{Deserialize, Deserializer, Serialize};
use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::io::Write as _;
use std::path::Path;

/// History columns listed by [`print_summary`]; the rest are in the JSON.
const PRINTED_COLUMNS: usize = 20;

#[derive(Clone, Debug, Default, Serialize, Deserialize)]
#[serde(default)]
pub struct Summary {
    pub job: String,
    pub deck: String,
    pub railfe_version: String,
    pub nodes: usize,
    pub elements: usize,
    /// ABAQUS element type name to count.
    pub elements_by_type: BTreeMap<String, usize>,
    pub dofs: usize,
    pub threads: usize,
    pub steps: Vec<StepSummary>,
    pub increments: u64,
    #[serde(deserialize_with = "nan_if_null")]
    pub dt_min: f64,
    #[serde(deserialize_with = "nan_if_null")]
    pub dt_max: f64,
    #[serde(deserialize_with = "nan_if_null")]
    pub wall_time_s: f64,
    /// Element updates per wall second: elements x increments / wall time.
    #[serde(deserialize_with = "nan_if_null")]
    pub element_cycles_per_second: f64,
    #[serde(deserialize_with = "nan_if_null")]
    pub ns_per_element_increment: f64,
    /// With `*Output, field, envelope`: the wall time of its sampling per element and
    /// sampled state (ns), part of `ns_per_element_increment`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub envelope_ns_per_element_increment: Option<f64>,
    /// The largest energy balance error seen, as the solver measures it (relative).
    #[serde(deserialize_with = "nan_if_null")]
    pub max_energy_error: f64,
    /// Why the run stopped early, `None` for a complete run.
    pub aborted: Option<String>,
    /// The run was stopped by a signal (SIGINT, SIGTERM) and can be continued from its
    /// restart point.
    #[serde(default)]
    pub interrupted: bool,
    /// Peaks of every history output column.
    pub history: Vec<ColumnStats>,
    /// Energy terms at the end of the run (ALLKE, ALLIE, ...).
    #[serde(deserialize_with = "map_nan_if_null")]
    pub energy_final: BTreeMap<String, f64>,
    /// Contact pairs and what their search cost, when the model has contact.
    pub contact: Option<ContactSummary>,
    pub files: Files,
    /// Natural frequencies (Hz) found by `*Frequency` steps, ascending per step.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    #[serde(deserialize_with = "vec_nan_if_null")]
    pub frequencies: Vec<f64>,
}

#[derive(Clone, Debug, Default, Serialize, Deserialize)]
#[serde(default)]
pub struct ContactSummary {
    pub pairs: usize,
    /// Bucket-grid builds (the first, and each rebuild motion required).
    pub search_builds: usize,
    /// Wall time spent in contact (search, projection, forces).
    #[serde(deserialize_with = "nan_if_null")]
    pub wall_time_s: f64,
}

fn is_zero(v: &f64) -> bool {
    *v == 0.0
}

#[derive(Clone, Debug, Default, Serialize, Deserialize)]
#[serde(default)]
pub struct StepSummary {
    pub name: String,
    #[serde(deserialize_with = "nan_if_null")]
    pub time_period: f64,
    pub increments: u64,
    #[serde(deserialize_with = "nan_if_null")]
    pub dt_min: f64,
    #[serde(deserialize_with = "nan_if_null")]
    pub dt_max: f64,
    #[serde(deserialize_with = "nan_if_null")]
    pub wall_time_s: f64,
    /// Mass added by `*Fixed/Variable Mass Scaling` at the step's end (kg).
    #[serde(default, skip_serializing_if = "is_zero")]
    pub added_mass_kg: f64,
    /// What set the stable increment at the step's start ("element E12 (C3D8R)").
    #[serde(default, skip_serializing_if = "String::is_empty")]
    pub dt_set_by: String,
}

/// The files a run wrote, as paths the user can open (`None`: not written by this run).
#[derive(Clone, Debug, Default, Serialize, Deserialize)]
#[serde(default)]
pub struct Files {
    pub pvd: Option<String>,
    /// `<job>_envelope.pvd`: one envelope frame per step that asked for it.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub envelope_pvd: Option<String>,
    /// `<job>_peaks.pvd`: the frames at the peaks of the `reduce=MAX` history columns.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub peaks_pvd: Option<String>,
    /// `<job>_profiles.pvd`: the beams drawn with their sections (`run --beam-profiles`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub profiles_pvd: Option<String>,
    pub history_csv: Option<String>,
    pub energy_csv: Option<String>,
    pub sta: String,
    /// `<job>.msg`: the run's warnings.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub msg: Option<String>,
    /// The last restart point (`<job>.restart`), when one was written.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub restart: Option<String>,
    /// PNG figures of the run (written by `railfe run` after the solver).
    pub plots: Vec<String>,
    /// frequencies.csv and the mode-shape .pvd of `*Frequency` steps.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub modes: Vec<String>,
}

/// `summary.json` as `railfe run` writes it: the solver's summary and the post-processing
/// results beside its fields.
#[derive(Clone, Debug, Default, Serialize, Deserialize)]
pub struct SummaryFile {
    #[serde(flatten)]
    pub summary: Summary,
    /// P0, P1, P2 of each wheel-rail force column (`post::run_impact`), by column name; empty
    /// (and not written) when the run has none or they cannot be told.
    #[serde(default, skip_serializing_if = "BTreeMap::is_empty")]
    pub impact: BTreeMap<String, ColumnImpact>,
}

/// Write `summary` as pretty JSON to `path`, atomically.
pub fn write_summary(path: &Path, summary: &Summary) -> Result<(), Error> {
    write_json(path, summary)
}

/// Write the whole `summary.json` (summary and impact) to `path`, atomically.
pub fn write_summary_file(path: &Path, file: &SummaryFile) -> Result<(), Error> {
    write_json(path, file)
}

fn write_json(path: &Path, value: &impl Serialize) -> Result<(), Error> {
    write_atomically(path, |w| {
        serde_json::to_writer_pretty(&mut *w, value).map_err(other_error)?;
        w.write_all(b"\n")
    })
}

/// Read a `summary.json` back (a `null` number is NaN; fields it lacks take their defaults).
pub fn read_summary(path: &Path) -> Result<SummaryFile, Error> {
    let text = std::fs::read_to_string(path)
        .map_err(|e| Error::io(format!("reading {}", path.display()), e))?;
    serde_json::from_str(&text).map_err(|e| {
        Error::io(
            format!("reading {}", path.display()),
            std::io::Error::other(e),
        )
    })
}

/// A number written as `null` (non-finite) reads back as NaN.
pub(crate) fn nan_if_null<'de, D: Deserializer<'de>>(d: D) -> Result<f64, D::Error> {
    Ok(Option::<f64>::deserialize(d)?.unwrap_or(f64::NAN))
}

fn map_nan_if_null<'de, D: Deserializer<'de>>(d: D) -> Result<BTreeMap<String, f64>, D::Error> {
    let map = BTreeMap::<String, Option<f64>>::deserialize(d)?;
    Ok(map
        .into_iter()
        .map(|(k, v)| (k, v.unwrap_or(f64::NAN)))
        .collect())
}

fn vec_nan_if_null<'de, D: Deserializer<'de>>(d: D) -> Result<Vec<f64>, D::Error> {
    let v = Vec::<Option<f64>>::deserialize(d)?;
    Ok(v.into_iter().map(|x| x.unwrap_or(f64::NAN)).collect())
}

/// The short summary printed at the end of every run.
pub fn print_summary(summary: &Summary) -> String {
    let s = summary;
    let mut out = String::new();
    // Writing into a String cannot fail: the results are ignored.
    let _ = writeln!(
        out,
        "railfe {}: job {} ({})",
        s.railfe_version, s.job, s.deck
    );
    let by_type: Vec<String> = s
        .elements_by_type
        .iter()
        .map(|(name, n)| format!("{n} {name}"))
        .collect();
    let _ = writeln!(
        out,
        "  model     {} nodes, {} elements ({}), {} dofs, {} threads",
        s.nodes,
        s.elements,
        by_type.join(", "),
        s.dofs,
        s.threads
    );
    for step in &s.steps {
        let set_by = if step.dt_set_by.is_empty() {
            String::new()
        } else {
            format!(" (set by {})", step.dt_set_by)
        };
        let _ = writeln!(
            out,
            "  step      {}: period {:.4e} s, {} increments, dt {:.3e} .. {:.3e} s{set_by}, wall {:.2} s",
            step.name, step.time_period, step.increments, step.dt_min, step.dt_max, step.wall_time_s
        );
    }
    let _ = writeln!(
        out,
        "  run       {} increments, dt {:.3e} .. {:.3e} s, wall {:.2} s, {:.3e} element-cycles/s ({:.0} ns per element-increment)",
        s.increments,
        s.dt_min,
        s.dt_max,
        s.wall_time_s,
        s.element_cycles_per_second,
        s.ns_per_element_increment
    );
    let _ = writeln!(
        out,
        "  energy    max balance error {:.3e}",
        s.max_energy_error
    );
    if s.max_energy_error > crate::energy::ENERGY_ERROR_LIMIT {
        let _ = writeln!(
            out,
            "  WARNING   the energy balance error {:.1} % is over {:.0} %: the results are not trustworthy (see <job>.msg)",
            100.0 * s.max_energy_error,
            100.0 * crate::energy::ENERGY_ERROR_LIMIT
        );
    }
    if let Some(c) = &s.contact {
        let _ = writeln!(
            out,
            "  contact   {} pairs, {} search builds, {:.3} s of the wall time",
            c.pairs, c.search_builds, c.wall_time_s
        );
    }
    if let Some(reason) = &s.aborted {
        let _ = writeln!(out, "  ABORTED   {reason}");
    }
    if !s.history.is_empty() {
        // Forces and stresses first: they are what a joint study looks at.
        let key = |c: &&ColumnStats| {
            !["CFN", "CFS", "CPRESS", "MISES"]
                .iter()
                .any(|k| c.name.starts_with(k))
        };
        let mut shown: Vec<&ColumnStats> = s.history.iter().collect();
        shown.sort_by_key(key);
        let width = shown
            .iter()
            .take(PRINTED_COLUMNS)
            .map(|c| c.name.len())
            .max()
            .unwrap_or(0);
        let _ = writeln!(
            out,
            "  peaks     {:<width$}  {:>11} {:>11}  {:>11} {:>11}",
            "history", "max", "at t", "min", "at t"
        );
        for c in shown.iter().take(PRINTED_COLUMNS) {
            let _ = writeln!(
                out,
                "            {:<width$}  {:>11.4e} {:>11.4e}  {:>11.4e} {:>11.4e}",
                c.name, c.max, c.time_of_max, c.min, c.time_of_min
            );
        }
        if s.history.len() > PRINTED_COLUMNS {
            let _ = writeln!(
                out,
                "            ... {} more columns in the summary JSON",
                s.history.len() - PRINTED_COLUMNS
            );
        }
    }
    let f = &s.files;
    let files = [
        ("ParaView", f.pvd.as_deref()),
        ("envelope", f.envelope_pvd.as_deref()),
        ("peaks", f.peaks_pvd.as_deref()),
        ("profiles", f.profiles_pvd.as_deref()),
        ("history", f.history_csv.as_deref()),
        ("energy", f.energy_csv.as_deref()),
        ("status", Some(f.sta.as_str())),
    ];
    for (what, path) in files {
        if let Some(path) = path.filter(|p| !p.is_empty()) {
            let _ = writeln!(out, "  {what:<9} {path}");
        }
    }
    for plot in &f.plots {
        let _ = writeln!(out, "  plot      {plot}");
    }
    // The mode table and the collection; the frames are listed in the JSON.
    for file in f.modes.iter().filter(|m| !m.ends_with(".vtu")) {
        let _ = writeln!(out, "  modes     {file}");
    }
    if !s.frequencies.is_empty() {
        let shown: Vec<String> = s
            .frequencies
            .iter()
            .take(8)
            .map(|f| format!("{f:.2}"))
            .collect();
        let more = s.frequencies.len().saturating_sub(8);
        let tail = if more > 0 {
            format!(" (+{more} more)")
        } else {
            String::new()
        };
        let _ = writeln!(out, "  frequencies Hz  {}{tail}", shown.join(", "));
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn example() -> Summary {
        Summary {
            job: "joint".into(),
            deck: "joint.inp".into(),
            railfe_version: "0.1.0".into(),
            nodes: 12,
            elements: 3,
            elements_by_type: [("B31".to_string(), 1), ("C3D8R".to_string(), 2)].into(),
            dofs: 40,
            threads: 2,
            steps: vec![StepSummary {
                name: "Impact".into(),
                time_period: 1e-3,
                increments: 100,
                dt_min: 1e-5,
                dt_max: 1e-5,
                wall_time_s: 0.5,
                added_mass_kg: 0.0,
                dt_set_by: "element E7 (C3D8R)".into(),
            }],
            increments: 100,
            dt_min: 1e-5,
            dt_max: 1e-5,
            wall_time_s: 0.5,
            element_cycles_per_second: 600.0,
            ns_per_element_increment: 1.0e6 / 0.6,
            envelope_ns_per_element_increment: None,
            max_energy_error: 1e-3,
            aborted: None,
            history: vec![ColumnStats {
                name: "U2:Rail-1.N5".into(),
                max: 1.5e-3,
                time_of_max: 4e-4,
                min: f64::NEG_INFINITY,
                time_of_min: f64::NAN,
            }],
            energy_final: [("ALLKE".to_string(), 2.5)].into(),
            interrupted: false,
            contact: None,
            files: Files {
                pvd: Some("out/joint.pvd".into()),
                envelope_pvd: None,
                peaks_pvd: Some("out/joint_peaks.pvd".into()),
                profiles_pvd: None,
                history_csv: Some("out/history.csv".into()),
                energy_csv: None,
                sta: "out/joint.sta".into(),
                msg: None,
                restart: None,
                plots: vec![],
                modes: vec![],
            },
            frequencies: vec![],
        }
    }

    #[test]
    fn json_has_expected_keys_and_nulls_for_non_finite() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("summary.json");
        write_summary(&path, &example()).unwrap();
        assert!(!super::super::temporary_path(&path).exists());
        let text = std::fs::read_to_string(&path).unwrap();
        let v: serde_json::Value = serde_json::from_str(&text).unwrap();
        for key in [
            "job",
            "deck",
            "railfe_version",
            "nodes",
            "elements",
            "elements_by_type",
            "dofs",
            "threads",
            "steps",
            "increments",
            "dt_min",
            "dt_max",
            "wall_time_s",
            "element_cycles_per_second",
            "ns_per_element_increment",
            "max_energy_error",
            "aborted",
            "history",
            "energy_final",
            "files",
        ] {
            assert!(v.get(key).is_some(), "missing {key} in {text}");
        }
        assert_eq!(v["elements_by_type"]["C3D8R"], 2);
        assert_eq!(v["steps"][0]["name"], "Impact");
        assert_eq!(v["steps"][0]["time_period"], 1e-3);
        assert_eq!(v["aborted"], serde_json::Value::Null);
        assert_eq!(v["history"][0]["name"], "U2:Rail-1.N5");
        assert_eq!(v["history"][0]["max"], 1.5e-3);
        assert_eq!(v["history"][0]["min"], serde_json::Value::Null);
        assert_eq!(v["history"][0]["time_of_min"], serde_json::Value::Null);
        assert_eq!(v["energy_final"]["ALLKE"], 2.5);
        assert_eq!(v["files"]["pvd"], "out/joint.pvd");
        assert_eq!(v["files"]["energy_csv"], serde_json::Value::Null);
        assert_eq!(v["files"]["plots"], serde_json::json!([]));
    }

    #[test]
    fn summary_file_reads_back_with_nulls_as_nan_and_the_impact_beside() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("summary.json");
        let mut impact = BTreeMap::new();
        let column: ColumnImpact = serde_json::from_value(serde_json::json!({
            "P0": 123e3, "P0_window": [0.2, 0.25], "P0_drift": 0.01,
            "P1": 150e3, "t1": 0.29, "P1/P0": 1.22, "P2": 140e3, "t2": 0.293, "P2/P0": 1.14,
            "P2_max": 155e3, "t2_max": 0.31, "burst": [0.289, 0.291], "burst_crests": 2,
            "shocks_end": 0.4, "search_start": 0.287, "search_end": 0.293, "cutoff": 200.0,
            "passage": {"joint_x": 12.0, "wheel": "U1:N4106", "arrival": 0.29, "speed": 33.33},
            "running_step": "run"
        }))
        .unwrap();
        impact.insert("CFN:WHEEL-RAIL".to_string(), column);
        let file = SummaryFile {
            summary: example(),
            impact,
        };
        write_summary_file(&path, &file).unwrap();
        let text = std::fs::read_to_string(&path).unwrap();
        let v: serde_json::Value = serde_json::from_str(&text).unwrap();
        // The impact sits beside the summary's own keys.
        assert_eq!(v["impact"]["CFN:WHEEL-RAIL"]["P1"], 150e3);
        assert_eq!(v["job"], "joint");
        let back = read_summary(&path).unwrap();
        assert_eq!(back.impact, file.impact);
        assert_eq!(back.summary.steps[0].name, "Impact");
        let stats = &back.summary.history[0];
        assert_eq!(stats.max, 1.5e-3);
        assert!(stats.min.is_nan() && stats.time_of_min.is_nan());
        // A summary without `impact` (the solver's own) reads back with none.
        write_summary(&path, &example()).unwrap();
        assert!(read_summary(&path).unwrap().impact.is_empty());
    }

    #[test]
    fn printed_summary_names_size_speed_peaks_and_files() {
        let mut s = example();
        s.aborted = Some("unstable at element 7".into());
        let text = print_summary(&s);
        assert!(
            text.contains("12 nodes, 3 elements (1 B31, 2 C3D8R), 40 dofs"),
            "{text}"
        );
        assert!(
            text.contains("Impact: period 1.0000e-3 s, 100 increments"),
            "{text}"
        );
        assert!(
            text.contains("dt 1.000e-5 .. 1.000e-5 s (set by element E7 (C3D8R))"),
            "{text}"
        );
        assert!(text.contains("6.000e2 element-cycles/s"), "{text}");
        assert!(text.contains("ABORTED   unstable at element 7"), "{text}");
        assert!(text.contains("U2:Rail-1.N5"), "{text}");
        assert!(text.contains("1.5000e-3"), "{text}");
        assert!(
            text.contains("out/joint.pvd") && text.contains("out/history.csv"),
            "{text}"
        );
        assert!(text.contains("  status    out/joint.sta"), "{text}");
        assert!(text.contains("  peaks     out/joint_peaks.pvd"), "{text}");
        assert!(!text.contains("profiles"), "{text}");
    }

    #[test]
    fn long_histories_are_cut_in_the_printed_summary() {
        let mut s = example();
        s.history = (0..25)
            .map(|i| ColumnStats {
                name: format!("c{i}"),
                max: 1.0,
                time_of_max: 0.0,
                min: 0.0,
                time_of_min: 0.0,
            })
            .collect();
        let text = print_summary(&s);
        assert!(text.contains(" c19 ") && !text.contains(" c20 "), "{text}");
        assert!(text.contains("5 more columns"), "{text}");
    }
}

/// P0, P1, P2 of one force column, as summary.json's `impact` holds them (N, s).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ColumnImpact {
    #[serde(rename = "P0")]
    pub p0: f64,
    /// The approach window P0 is the mean of (`None`: P0 given).
    #[serde(rename = "P0_window")]
    pub p0_window: Option<(f64, f64)>,
    /// |second-half mean - first-half mean| / P0 over the window.
    #[serde(rename = "P0_drift")]
    pub p0_drift: f64,
    #[serde(rename = "P1")]
    pub p1: f64,
    pub t1: f64,
    #[serde(rename = "P1/P0")]
    pub p1_factor: f64,
    #[serde(rename = "P2")]
    pub p2: f64,
    pub t2: f64,
    #[serde(rename = "P2/P0")]
    pub p2_factor: f64,
    /// The largest low-pass force after the first burst and when.
    #[serde(rename = "P2_max")]
    pub p2_max: f64,
    pub t2_max: f64,
    /// Span of the first burst and its strong crests.
    pub burst: (f64, f64),
    pub burst_crests: usize,
    pub shocks_end: f64,
    pub search_start: f64,
    /// The latest time the first burst may begin (`None`: the end of the record).
    pub search_end: Option<f64>,
    pub cutoff: f64,
    /// The joint passage the peaks are framed by (`None`: a search start given).
    pub passage: Option<JointPassage>,
    /// The step in which the wheel reaches the joint.
    pub running_step: Option<String>,
}

/// The first wheel reaching the joint.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct JointPassage {
    /// Joint position (x of the gap centre), m.
    pub joint_x: f64,
    /// The history column of the wheel's horizontal displacement (`U1:N4106`).
    pub wheel: String,
    /// When the wheel centre reaches `joint_x`, s.
    pub arrival: f64,
    /// The wheel's speed there, m/s.
    pub speed: f64,
}
