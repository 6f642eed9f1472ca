//! `railfe validate jointed-rail-2d`: the parameter studies of Girma's thesis (seed 003,
//! chapter 4) run on the generated 2D jointed-rail model, and a report comparing railfe
//! with the thesis' values and trends.
//!
//! Each case is the thesis model (`JointedRail2dParams::default()`) with one parameter
//! changed; the wheel starts `APPROACH` m before the joint and runs `DEPARTURE` m past it,
//! which covers the joint's impact and the passage (the thesis runs its wheel over the whole
//! 24 m; the far ends add nothing at the joint). Every case writes its deck, its run
//! directory and a line of the report; the runner never adjusts a parameter to meet a
//! target. The report (`REPORT.md` with PNG figures) says where railfe and the thesis
//! disagree.

use crate::error::Error;
use crate::mesh::jointed_rail_2d::{JointSupport, JointedRail2dParams};
use crate::post::impact::{impact_peaks, ImpactOptions};
use crate::post::plot::{self, History};
use crate::solver::{self, RunOptions};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// Wheel travel before the joint (m): the acceleration transient has died out by then.
const APPROACH: f64 = 3.0;
/// Wheel travel past the joint (m).
const DEPARTURE: f64 = 2.0;
/// The thesis' joint-bar von Mises peak (003 section 4, Figs. 4.39-4.40): 0.12 GPa.
const THESIS_BAR_MISES: f64 = 0.12e9;

/// What the runner measures in one run.
#[derive(Clone, Debug, Default)]
pub struct CaseResult {
    pub study: String,
    pub label: String,
    pub params: JointedRail2dParams,
    /// Peak of the joint bar's largest von Mises stress over the running step (Pa).
    pub bar_mises: f64,
    /// Largest |U2| of the rail nodes at the joint, of the sleepers and of the ballast
    /// under them, over the running step (m).
    pub rail_u2: f64,
    pub sleeper_u2: f64,
    pub ballast_u2: f64,
    /// Impact peaks of the leading wheel (N) and the static load they are relative to.
    pub p1: f64,
    pub p2: f64,
    pub p0: f64,
    pub energy_error: f64,
    pub wall_s: f64,
    pub run_dir: PathBuf,
}

/// One case: a label and its parameters.
struct Case {
    study: &'static str,
    label: String,
    params: JointedRail2dParams,
}

/// The run options of the validation.
#[derive(Clone, Debug)]
pub struct ValidateOptions {
    /// Where REPORT.md, the figures, decks and runs go (validation/jointed-rail-2d).
    pub dir: PathBuf,
    pub threads: usize,
    /// Only the cases whose label contains this text.
    pub only: Option<String>,
}

/// The thesis model with the wheel starting APPROACH before the joint and running to
/// DEPARTURE after it, at speed `v`.
fn base(v: f64) -> JointedRail2dParams {
    let mut p = JointedRail2dParams::default();
    set_speed(&mut p, v);
    p
}

fn set_speed(p: &mut JointedRail2dParams, v: f64) {
    p.speed = v;
    p.start_x = p.joint_x - APPROACH - 0.5 * v * p.accelerate_time;
    p.run_time = p.accelerate_time + (APPROACH + DEPARTURE) / v;
    // Frames every 5 mm of travel would be thousands: ParaView frames every 20 ms.
    p.field_interval = 0.02;
}

fn kmh(v_kmh: f64) -> f64 {
    v_kmh / 3.6
}

fn cases() -> Vec<Case> {
    let v0 = JointedRail2dParams::default().speed;
    let mut cases = Vec::new();
    let mut push = |study: &'static str, label: String, params: JointedRail2dParams| {
        cases.push(Case {
            study,
            label,
            params,
        })
    };
    push("base", "base".into(), base(v0));
    for v in [60.0, 160.0, 200.0] {
        push("speed", format!("speed-{v:.0}kmh"), base(kmh(v)));
    }
    for k in [50e6, 150e6, 200e6, 500e6] {
        let mut p = base(v0);
        p.pad_stiffness = k;
        push("pad", format!("pad-{:.0}MNm", k / 1e6), p);
    }
    let mut p = base(v0);
    p.joint_support = JointSupport::Supported;
    push("support", "supported".into(), p);
    for n in [2, 3] {
        let mut p = base(v0);
        p.wheels = n;
        // The trailing wheels must cross the joint too.
        p.run_time += (n - 1) as f64 * p.wheel_spacing / v0;
        push("wheels", format!("wheels-{n}"), p);
    }
    for r in [0.40, 0.50] {
        let mut p = base(v0);
        p.wheel_radius = r;
        push("radius", format!("radius-{r:.2}m"), p);
    }
    let mut p = base(v0);
    p.dip_depth = 1e-3;
    push("dip", "dip-1mm".into(), p);
    cases
}

/// Run the studies and write the report; returns the report's path.
pub fn jointed_rail_2d(opts: &ValidateOptions) -> Result<PathBuf, Error> {
    let decks = opts.dir.join("decks");
    let runs = opts.dir.join("runs");
    std::fs::create_dir_all(&decks)
        .map_err(|e| Error::io(format!("creating {}", decks.display()), e))?;
    let mut results = Vec::new();
    let all = cases();
    let selected: Vec<&Case> = all
        .iter()
        .filter(|c| {
            opts.only
                .as_ref()
                .is_none_or(|o| c.label.contains(o.as_str()) || c.label == "base")
        })
        .collect();
    for (i, case) in selected.iter().enumerate() {
        eprintln!(
            "railfe validate: case {}/{}: {}",
            i + 1,
            selected.len(),
            case.label
        );
        results.push(run_case(case, &decks, &runs, opts.threads)?);
    }
    write_report(&opts.dir, &results)
}

fn run_case(case: &Case, decks: &Path, runs: &Path, threads: usize) -> Result<CaseResult, Error> {
    let deck_path = decks.join(format!("{}.inp", case.label));
    let text = crate::mesh::jointed_rail_2d::write_deck(&case.params);
    std::fs::write(&deck_path, text)
        .map_err(|e| Error::io(format!("writing {}", deck_path.display()), e))?;
    let model = crate::deck::read(&deck_path)?;
    let names = |set: &str| -> Vec<String> {
        model
            .nsets
            .get(set)
            .map(|s| s.members.iter().map(|&n| model.node_name(n)).collect())
            .unwrap_or_default()
    };
    let (rail, sleepers, ballast) = (
        names("JOINT-NODES"),
        names("JOINT-SLEEPERS"),
        names("JOINT-BALLAST"),
    );
    let run_dir = runs.join(&case.label);
    let mut opts = RunOptions::new(run_dir.clone(), &case.label);
    opts.threads = threads;
    opts.quiet = true;
    let started = std::time::Instant::now();
    let outcome = solver::run(model, &opts)?;
    if let Some(e) = outcome.aborted {
        return Err(Error::Run(e));
    }
    let wall_s = started.elapsed().as_secs_f64();
    let p = &case.params;
    let h = History::read(&run_dir.join("history.csv"))?;
    let t_run = p.settle_time;
    let peak_abs = |cols: &[String]| -> f64 {
        let mut m: f64 = 0.0;
        for c in cols {
            let name = format!("U2:{c}");
            if let Some(j) = h.columns.iter().position(|x| *x == name) {
                for (k, &t) in h.time.iter().enumerate() {
                    if t >= t_run {
                        m = m.max(h.values[j][k].abs());
                    }
                }
            }
        }
        m
    };
    let column = |name: &str| h.columns.iter().position(|c| c == name);
    let bar_mises = column("MISES:max(JOINTBAR)")
        .map(|j| {
            h.time
                .iter()
                .zip(&h.values[j])
                .filter(|(t, _)| **t >= t_run)
                .fold(0.0_f64, |m, (_, v)| m.max(*v))
        })
        .unwrap_or(0.0);
    // The leading wheel's contact force: the first CFN column (one pair per wheel or one
    // pair for all; see the generated deck).
    let cfn = h
        .columns
        .iter()
        .position(|c| c.starts_with("CFN:"))
        .ok_or_else(|| {
            Error::io(
                "reading the history",
                std::io::Error::other("no CFN column"),
            )
        })?;
    let t_joint = t_run
        + p.accelerate_time
        + (p.joint_x - (p.start_x + 0.5 * p.speed * p.accelerate_time)) / p.speed;
    let peaks = impact_peaks(
        &h.time,
        &h.values[cfn],
        &ImpactOptions {
            start: Some(t_joint),
            static_load: Some(p.wheel_load),
            ..ImpactOptions::default()
        },
    )?;
    Ok(CaseResult {
        study: case.study.to_string(),
        label: case.label.clone(),
        params: case.params.clone(),
        bar_mises,
        rail_u2: peak_abs(&rail),
        sleeper_u2: peak_abs(&sleepers),
        ballast_u2: peak_abs(&ballast),
        p1: peaks.p1.value,
        p2: peaks.p2.value,
        p0: p.wheel_load,
        energy_error: outcome.summary.max_energy_error,
        wall_s,
        run_dir,
    })
}

/// Pass/fail of a check, and the line of the table it makes.
struct Check {
    what: String,
    thesis: String,
    railfe: String,
    pass: bool,
}

fn monotone(values: &[f64], increasing: bool) -> bool {
    values
        .windows(2)
        .all(|w| if increasing { w[1] > w[0] } else { w[1] < w[0] })
}

fn mm(x: f64) -> String {
    format!("{:.3} mm", 1e3 * x)
}

fn write_report(dir: &Path, results: &[CaseResult]) -> Result<PathBuf, Error> {
    let by = |label: &str| results.iter().find(|r| r.label == label);
    let study = |s: &str| -> Vec<&CaseResult> {
        let mut v: Vec<&CaseResult> = results.iter().filter(|r| r.study == s).collect();
        if let Some(b) = by("base") {
            v.push(b);
        }
        v
    };
    let mut checks = Vec::new();
    let mut figures = Vec::new();
    if let Some(b) = by("base") {
        let err = (b.bar_mises - THESIS_BAR_MISES) / THESIS_BAR_MISES;
        checks.push(Check {
            what: "joint-bar von Mises peak, thesis settings".into(),
            thesis: "0.12 GPa (Figs. 4.39-4.40)".into(),
            railfe: format!("{:.4} GPa ({:+.0} %)", b.bar_mises / 1e9, 100.0 * err),
            pass: err.abs() <= 0.25,
        });
    }
    // Speed: rail displacement at the joint grows with speed.
    let mut speed = study("speed");
    speed.sort_by(|a, b| a.params.speed.total_cmp(&b.params.speed));
    if speed.len() > 1 {
        let u: Vec<f64> = speed.iter().map(|r| r.rail_u2).collect();
        checks.push(Check {
            what: "rail displacement at the joint vs speed (60, 120, 160, 200 km/h)".into(),
            thesis: "grows with speed (section 4, speed figures)".into(),
            railfe: u.iter().map(|&x| mm(x)).collect::<Vec<_>>().join(", "),
            pass: monotone(&u, true),
        });
        let pts = |f: fn(&CaseResult) -> f64| -> Vec<(f64, f64)> {
            speed
                .iter()
                .map(|r| (3.6 * r.params.speed, 1e3 * f(r)))
                .collect()
        };
        figures.push(plot::plot_series(
            &dir.join("speed_displacement.png"),
            "Peak vertical displacement at the joint vs speed",
            "speed (km/h)",
            "max |U2| (mm)",
            &[
                ("rail".into(), pts(|r| r.rail_u2)),
                ("sleeper".into(), pts(|r| r.sleeper_u2)),
                ("ballast".into(), pts(|r| r.ballast_u2)),
            ],
        )?);
    }
    let mut pad = study("pad");
    pad.sort_by(|a, b| a.params.pad_stiffness.total_cmp(&b.params.pad_stiffness));
    if pad.len() > 1 {
        let s: Vec<f64> = pad.iter().map(|r| r.bar_mises).collect();
        checks.push(Check {
            what: "joint-bar von Mises peak vs pad stiffness (50, 100, 150, 200, 500 MN/m)".into(),
            thesis: "falls as the pads stiffen".into(),
            railfe: s
                .iter()
                .map(|&x| format!("{:.1} MPa", x / 1e6))
                .collect::<Vec<_>>()
                .join(", "),
            pass: monotone(&s, false),
        });
        let u: Vec<f64> = pad.iter().map(|r| r.rail_u2).collect();
        checks.push(Check {
            what: "rail displacement at the joint vs pad stiffness".into(),
            thesis: "larger for softer pads".into(),
            railfe: u.iter().map(|&x| mm(x)).collect::<Vec<_>>().join(", "),
            pass: monotone(&u, false),
        });
        figures.push(plot::plot_series(
            &dir.join("pad_stiffness.png"),
            "Joint-bar von Mises peak and rail displacement vs pad stiffness",
            "pad stiffness (MN/m)",
            "MPa / (0.1 mm)",
            &[
                (
                    "joint-bar von Mises peak (MPa)".into(),
                    pad.iter()
                        .map(|r| (r.params.pad_stiffness / 1e6, r.bar_mises / 1e6))
                        .collect(),
                ),
                (
                    "rail max |U2| (0.1 mm)".into(),
                    pad.iter()
                        .map(|r| (r.params.pad_stiffness / 1e6, 1e4 * r.rail_u2))
                        .collect(),
                ),
            ],
        )?);
    }
    if let (Some(b), Some(s)) = (by("base"), by("supported")) {
        checks.push(Check {
            what: "supported vs suspended joint: sleeper and ballast displacement".into(),
            thesis: "the supported joint loads sleeper and ballast more (Figs. 4.26-4.27)".into(),
            railfe: format!(
                "sleeper {} vs {}, ballast {} vs {}",
                mm(s.sleeper_u2),
                mm(b.sleeper_u2),
                mm(s.ballast_u2),
                mm(b.ballast_u2)
            ),
            pass: s.sleeper_u2 > b.sleeper_u2 && s.ballast_u2 > b.ballast_u2,
        });
        checks.push(Check {
            what: "supported vs suspended joint: rail displacement".into(),
            thesis: "smaller for the supported joint (Fig. 4.26)".into(),
            railfe: format!("{} vs {}", mm(s.rail_u2), mm(b.rail_u2)),
            pass: s.rail_u2 < b.rail_u2,
        });
    }
    let mut report = String::new();
    let _ = writeln!(
        report,
        "# Validation: the 2D jointed-rail model (Girma, seed 003)\n"
    );
    let _ = writeln!(
        report,
        "Written by `railfe validate jointed-rail-2d`. Each case is the generated thesis model \
         (`railfe mesh jointed-rail-2d --print-defaults`) with one parameter changed; the wheel \
         starts {APPROACH} m before the joint and runs {DEPARTURE} m past it. Decks are in \
         `decks/`, runs in `runs/` (not committed). No parameter was adjusted to meet a target.\n"
    );
    let _ = writeln!(
        report,
        "## Checks\n\n| check | thesis | railfe | result |\n|---|---|---|---|"
    );
    for c in &checks {
        let _ = writeln!(
            report,
            "| {} | {} | {} | {} |",
            c.what,
            c.thesis,
            c.railfe,
            if c.pass { "pass" } else { "FAIL" }
        );
    }
    let _ = writeln!(
        report,
        "\n## All cases\n\n| case | joint-bar Mises (MPa) | rail U2 (mm) | sleeper U2 (mm) | ballast U2 (mm) | P1 (kN) | P2 (kN) | P1/P0 | P2/P0 | energy error | wall (s) |\n|---|---|---|---|---|---|---|---|---|---|---|"
    );
    for r in results {
        let _ = writeln!(
            report,
            "| {} | {:.1} | {:.3} | {:.3} | {:.3} | {:.1} | {:.1} | {:.2} | {:.2} | {:.1e} | {:.0} |",
            r.label,
            r.bar_mises / 1e6,
            1e3 * r.rail_u2,
            1e3 * r.sleeper_u2,
            1e3 * r.ballast_u2,
            r.p1 / 1e3,
            r.p2 / 1e3,
            r.p1 / r.p0,
            r.p2 / r.p0,
            r.energy_error,
            r.wall_s
        );
    }
    if !figures.is_empty() {
        let _ = writeln!(report, "\n## Figures\n");
        for f in &figures {
            let name = f
                .file_name()
                .map(|s| s.to_string_lossy().into_owned())
                .unwrap_or_default();
            let _ = writeln!(report, "![{name}]({name})\n");
        }
    }
    let path = dir.join("REPORT.md");
    std::fs::write(&path, report)
        .map_err(|e| Error::io(format!("writing {}", path.display()), e))?;
    Ok(path)
}
