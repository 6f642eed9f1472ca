//! The impact of a run: P0, P1 and P2 (definitions in `post::impact`) of every wheel-rail
//! force column, framed by the joint passage (`post::passage`) and the run's steps. This is
//! the one function behind the printed run summary, summary.json's `impact`, the figures and
//! `railfe post impact`, so they agree.
//!
//! Framing, each part overridable ([`ImpactRequest`]):
//! - the arrival: when the first wheel centre reaches the joint (deck sets and the wheel's
//!   U1 history, see `post::passage`), the deck named in summary.json;
//! - the search start: [`ImpactRequest::lead`] (0.1 m) of wheel travel before the arrival,
//!   and the search end as far after it (the first burst must begin in between);
//! - the running step: the step (from summary.json's steps) in which the wheel reaches the
//!   joint, together with the steps just before it that only continue it (the deck gives
//!   them the same boundary conditions, loads, damping and mass scaling: a step that only
//!   changes the output, such as the jointed-rail generator's `cross` at a finer history
//!   interval); P0 is measured over the [`ImpactRequest::p0_window`] (50 ms) before the
//!   search start, but not before the running step starts (so the load ramp and the
//!   acceleration are never averaged in), and must be settled (`post::impact`).
//!
//! When the arrival cannot be told (no deck, no rails, no wheel displacement, the wheel never
//! reaches the joint) it is an error that says which and which option to give, never a P0 of
//! zero.

use super::history::History;
use super::impact::{impact_peaks, ImpactOptions, ImpactPeaks, P0_WINDOW};
use super::passage::{self, JointPassage};
use super::spectrum::SignalError;
use crate::error::Error;
use crate::output::summary::{read_summary, Summary};
use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// Default distance of wheel travel before the joint at which the P1 search starts, m.
pub const LEAD: f64 = 0.1;

/// What the caller fixes instead of reading it from the run (`None`: from the run).
#[derive(Clone, Debug, PartialEq)]
pub struct ImpactRequest {
    /// Force columns (default: every `CFN:` column whose name contains `WHEEL`).
    pub columns: Vec<String>,
    /// Joint position, m.
    pub joint_x: Option<f64>,
    /// The wheel's U1 column.
    pub wheel: Option<String>,
    /// When the first wheel reaches the joint, s.
    pub arrival: Option<f64>,
    /// When the P1 search starts, s (default: `lead` before the arrival).
    pub search_start: Option<f64>,
    /// Wheel travel before the joint at which the search starts, m.
    pub lead: f64,
    /// Static wheel load P0, N.
    pub static_load: Option<f64>,
    /// Length of the approach window P0 is measured over, s.
    pub p0_window: f64,
    /// Cut-off between the P2 and P1 bands, Hz.
    pub cutoff: f64,
}

impl Default for ImpactRequest {
    fn default() -> Self {
        ImpactRequest {
            columns: Vec::new(),
            joint_x: None,
            wheel: None,
            arrival: None,
            search_start: None,
            lead: LEAD,
            static_load: None,
            p0_window: P0_WINDOW,
            cutoff: ImpactOptions::default().cutoff,
        }
    }
}

pub use crate::output::summary::ColumnImpact;

impl ColumnImpact {
    fn new(p: &ImpactPeaks, passage: Option<&JointPassage>, step: Option<&str>) -> Self {
        ColumnImpact {
            p0: p.p0,
            p0_window: p.static_load.window,
            p0_drift: p.static_load.drift,
            p1: p.p1.value,
            t1: p.p1.time,
            p1_factor: p.p1.factor,
            p2: p.p2.value,
            t2: p.p2.time,
            p2_factor: p.p2.factor,
            p2_max: p.p2_max.value,
            t2_max: p.p2_max.time,
            burst: p.burst,
            burst_crests: p.burst_crests,
            shocks_end: p.shocks_end,
            search_start: p.search_start,
            search_end: p.search_end,
            cutoff: p.cutoff,
            passage: passage.cloned(),
            running_step: step.map(str::to_string),
        }
    }
}

/// The impact of every selected column of a run.
#[derive(Clone, Debug, PartialEq)]
pub struct RunImpact {
    pub passage: Option<JointPassage>,
    pub columns: BTreeMap<String, ColumnImpact>,
}

impl RunImpact {
    /// The impact as summary.json holds it (`None` when it holds none).
    pub fn from_columns(columns: BTreeMap<String, ColumnImpact>) -> Option<RunImpact> {
        let passage = columns.values().next()?.passage.clone();
        Some(RunImpact { passage, columns })
    }
}

/// The wheel-rail force columns of a history: `CFN:` columns whose name contains `WHEEL`.
pub fn wheel_rail_columns(history: &History) -> Vec<String> {
    history
        .columns
        .iter()
        .filter(|c| c.starts_with("CFN:") && c.to_ascii_uppercase().contains("WHEEL"))
        .cloned()
        .collect()
}

/// The impact of the run in `dir` (`history.csv`; the steps and the deck from `summary`, or
/// from `dir/summary.json` when `None`). `Ok(None)`: the run has no wheel-rail force column
/// and none was asked for.
pub fn run_impact(
    dir: &Path,
    summary: Option<&Summary>,
    req: &ImpactRequest,
) -> Result<Option<RunImpact>, Error> {
    let history = History::read(&dir.join("history.csv"))?;
    let columns = if req.columns.is_empty() {
        wheel_rail_columns(&history)
    } else {
        req.columns.clone()
    };
    if columns.is_empty() {
        return Ok(None);
    }
    let read;
    let summary = match summary {
        Some(s) => Some(s),
        None => {
            read = read_summary(&dir.join("summary.json")).ok();
            read.as_ref().map(|f| &f.summary)
        }
    };
    let frame = frame(dir, &history, summary, req)?;
    let mut out = BTreeMap::new();
    for column in &columns {
        let opts = ImpactOptions {
            start: Some(frame.search_start),
            end: frame.search_end,
            static_load: req.static_load,
            p0_window: Some(frame.p0_window),
            cutoff: req.cutoff,
            ..ImpactOptions::default()
        };
        let peaks = impact_peaks(&history.time, history.column(column)?, &opts)
            .map_err(|e| SignalError(format!("{column}: {e}")))?;
        let step = frame.step.as_deref();
        out.insert(
            column.clone(),
            ColumnImpact::new(&peaks, frame.passage.as_ref(), step),
        );
    }
    Ok(Some(RunImpact {
        passage: frame.passage,
        columns: out,
    }))
}

/// The times that frame the peaks of a run.
struct Frame {
    passage: Option<JointPassage>,
    search_start: f64,
    search_end: Option<f64>,
    p0_window: (f64, f64),
    step: Option<String>,
}

fn frame(
    dir: &Path,
    history: &History,
    summary: Option<&Summary>,
    req: &ImpactRequest,
) -> Result<Frame, Error> {
    let deck = match summary {
        Some(s) if !s.deck.is_empty() => locate_deck(dir, &s.deck),
        _ => None,
    };
    let needs_passage = !matches!((req.search_start, req.arrival), (Some(_), None));
    // The deck is needed for the passage (an unreadable one is then an error); for the
    // steps it only helps.
    let model = match &deck {
        Some(path) if needs_passage => Some(crate::deck::read(path)?),
        Some(path) => crate::deck::read(path).ok(),
        None => None,
    };
    let passage = if needs_passage {
        Some(find_passage(dir, history, model.as_ref(), req)?)
    } else {
        None
    };
    let continues = model.as_ref().map(continuing_steps).unwrap_or_default();
    let search_start = match (req.search_start, &passage) {
        (Some(s), _) => s,
        (None, Some(p)) if p.speed > 0.0 => p.arrival - req.lead / p.speed,
        (None, Some(p)) => {
            return Err(SignalError(format!(
                "the wheel's speed at the joint is unknown ({} m/s): give the search start \
                 (--search-start)",
                p.speed
            ))
            .into())
        }
        (None, None) => unreachable!("a passage is found unless a search start is given"),
    };
    let history_start = history.time.first().copied().unwrap_or(0.0);
    let steps = summary.map(step_starts).unwrap_or_default();
    let reference = passage.as_ref().map_or(search_start, |p| p.arrival);
    let index = steps.iter().rposition(|(start, _)| *start <= reference);
    let step = index.map(|k| steps[k].clone());
    // Back over the steps the running step only continues.
    let first = index.map(|mut k| {
        while k > 0 && continues.get(k).copied().unwrap_or(false) {
            k -= 1;
        }
        k
    });
    let floor = first
        .map_or(history_start, |k| steps[k].0)
        .max(history_start);
    // As far after the arrival as the search starts before it.
    let search_end = passage
        .as_ref()
        .filter(|p| p.arrival > search_start)
        .map(|p| 2.0 * p.arrival - search_start);
    Ok(Frame {
        passage,
        search_start,
        search_end,
        p0_window: ((search_start - req.p0_window).max(floor), search_start),
        step: step.map(|s| s.1),
    })
}

/// Per step, whether it only continues the step before it: the same boundary conditions,
/// concentrated and distributed loads, bolt loads, global damping and mass scaling (what it
/// may change is the output and the procedure's time period). The first step continues
/// nothing.
pub fn continuing_steps(model: &crate::model::Model) -> Vec<bool> {
    let loading = |s: &crate::model::Step| {
        serde_json::to_value((
            &s.boundaries,
            &s.cloads,
            &s.dloads,
            &s.bolt_loads,
            s.global_damping,
            &s.mass_scaling,
            s.explicit.bulk_viscosity,
            s.frequency.is_some(),
        ))
        .ok()
    };
    let keys: Vec<_> = model.steps.iter().map(loading).collect();
    (0..keys.len())
        .map(|k| k > 0 && keys[k].is_some() && keys[k] == keys[k - 1])
        .collect()
}

/// The start time and name of each step.
fn step_starts(summary: &Summary) -> Vec<(f64, String)> {
    let mut start = 0.0;
    summary
        .steps
        .iter()
        .map(|s| {
            let here = (start, s.name.clone());
            start += s.time_period;
            here
        })
        .collect()
}

/// The joint passage of the run, from the request where it says, else from the deck and the
/// history.
fn find_passage(
    dir: &Path,
    history: &History,
    model: Option<&crate::model::Model>,
    req: &ImpactRequest,
) -> Result<JointPassage, Error> {
    let cannot = |why: String| -> Error {
        SignalError(format!(
            "cannot tell when the wheel reaches the joint: {why}; give the arrival time \
             (--arrival) with the joint position (--joint-x), or the search start \
             (--search-start) and the static load (--static)"
        ))
        .into()
    };
    let joint_x = match (req.joint_x, &model) {
        (Some(x), _) => x,
        (None, Some(m)) => passage::joint_x(m)?,
        (None, None) if req.arrival.is_some() => f64::NAN,
        (None, None) => {
            return Err(cannot(format!(
                "no deck to read the joint position from (summary.json in {} names none, or \
                 it is not found)",
                dir.display()
            )))
        }
    };
    let wheels = match (&req.wheel, &model) {
        (Some(column), Some(m)) => Ok(vec![(
            column.clone(),
            passage::node_x_of_column(m, column)?,
        )]),
        (Some(column), None) => Err(format!(
            "the deck is needed for the undeformed x of the wheel `{column}`"
        )),
        (None, Some(m)) => passage::wheel_columns(m, history).map_err(|e| e.0),
        (None, None) => Err("no deck to find the wheels in".to_string()),
    };
    match (req.arrival, wheels) {
        (Some(arrival), wheels) => {
            // The arrival is given; the speed (for the lead) still comes from the wheel.
            let speed = wheels
                .ok()
                .and_then(|w| w.into_iter().next())
                .and_then(|(column, x0)| {
                    let x: Vec<f64> = history
                        .column(&column)
                        .ok()?
                        .iter()
                        .map(|u| x0 + u)
                        .collect();
                    let i = history
                        .time
                        .partition_point(|&t| t < arrival)
                        .clamp(1, x.len() - 1);
                    Some((
                        column,
                        (x[i] - x[i - 1]) / (history.time[i] - history.time[i - 1]),
                    ))
                });
            let (wheel, speed) = speed.unwrap_or_default();
            Ok(JointPassage {
                joint_x,
                wheel,
                arrival,
                speed,
            })
        }
        (None, Ok(wheels)) => Ok(passage::first_passage(history, &wheels, joint_x)?),
        (None, Err(why)) => Err(cannot(why)),
    }
}

/// The deck path recorded in a summary: as written if it exists (relative to the working
/// directory of the run), else relative to `dir`, else the file name inside `dir`.
pub fn locate_deck(dir: &Path, deck: &str) -> Option<PathBuf> {
    let deck = Path::new(deck);
    [
        deck.to_path_buf(),
        dir.join(deck),
        dir.join(deck.file_name().unwrap_or_default()),
    ]
    .into_iter()
    .find(|p| p.is_file())
}

/// The impact lines of the printed run summary (and of `railfe post impact`): the joint
/// passage, then per column P0 with its window, P1, P2 and P2max (times after the arrival
/// in ms when it is known).
pub fn describe(impact: &RunImpact) -> String {
    let mut out = String::new();
    let zero = impact.passage.as_ref().map(|p| p.arrival);
    if let Some(p) = &impact.passage {
        let _ = writeln!(
            out,
            "  joint     x = {:.4} m, first wheel ({}) there at t = {:.6} s, {:.3} m/s",
            p.joint_x, p.wheel, p.arrival, p.speed
        );
    }
    let at = |t: f64| match zero {
        Some(z) => format!("{:+.3} ms", 1e3 * (t - z)),
        None => format!("t = {t:.6} s"),
    };
    for (name, c) in &impact.columns {
        let p0_source = match c.p0_window {
            Some((a, b)) => format!("mean over {a:.4}-{b:.4} s"),
            None => "given".to_string(),
        };
        let _ = writeln!(
            out,
            "  impact    {name}: P0 = {:.2} kN ({p0_source}), P1 = {:.2} kN at {} ({:.3} P0), \
             P2 = {:.2} kN at {} ({:.3} P0), largest low-pass {:.2} kN at {}",
            c.p0 / 1e3,
            c.p1 / 1e3,
            at(c.t1),
            c.p1_factor,
            c.p2 / 1e3,
            at(c.t2),
            c.p2_factor,
            c.p2_max / 1e3,
            at(c.t2_max)
        );
    }
    out
}

/// The peak of the joint bar's von Mises history (`MISES:max(JOINTBAR)`), when it has one.
pub fn joint_bar_line(history: &History) -> Option<String> {
    let s = history.column("MISES:max(JOINTBAR)").ok()?;
    let (i, peak) = s
        .iter()
        .enumerate()
        .fold((0, f64::MIN), |m, (i, &v)| if v > m.1 { (i, v) } else { m });
    Some(format!(
        "  joint bar von Mises peak {:.1} MPa at {:.4} s\n",
        peak / 1e6,
        history.time[i]
    ))
}
