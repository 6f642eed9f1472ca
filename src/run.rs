//! A run: the model's steps in order on one prepared engine, their output schedules, the
//! observers that write the results, the energy-balance and stability checks, and the
//! summary at the end.
//!
//! A run can stop after any increment ([`RunControl::stop_after`]) and hand back its
//! [`State`]; [`resume`] continues such a state on a freshly prepared engine to the same
//! bits as a run that never stopped (restart is the same path as a fresh start).
//!
//! Restart points (`*Restart, write`, and on an interrupt) are that cut written to disk
//! with the output files' marks ([`crate::restart`]); [`restart`] continues the run in
//! its output directory from the last one, to files byte-identical to an uninterrupted
//! run's. An interrupt ([`request_interrupt`], which the CLI's SIGINT/SIGTERM handler
//! calls) ends the run after the current increment with a restart point, flushed files and
//! a summary marked `interrupted`. One run writes into an output directory at a time
//! ([`crate::output::lock`]).

use crate::energy::Energy;
use crate::energy::ENERGY_ERROR_LIMIT;
use crate::engine::time_increment::{self, StableIncrement};
use crate::engine::{Engine, Workspace};
use crate::error::{Error, RunError};
use crate::model::RestartRequest;
use crate::model::{Model, OutputInterval, Step};
use crate::output::beam_profiles::ProfileMesh;
use crate::output::envelope::Envelope;
use crate::output::lock::OutputLock;
use crate::output::messages::Messages;
use crate::output::observers::{FrameObserver, HistoryObserver, Observer, View};
use crate::output::peaks::PeakFrames;
use crate::output::requests::FieldSelection;
use crate::output::requests::{self, Schedule};
use crate::output::status::Progress;
use crate::output::summary::{Files, StepSummary, Summary};
use crate::restart::{OutputMarks, RestartPoint};
use crate::state::{State, StepRecord};
use crate::steps::explicit::{self, StepSetup};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Instant;

/// Set by [`request_interrupt`]; the time loop looks at it once per increment.
static INTERRUPT: AtomicBool = AtomicBool::new(false);

/// Ask the running run(s) of this process to stop after the current increment, write a
/// restart point and end cleanly. Async-signal-safe (one atomic store): the CLI's signal
/// handler calls it.
pub fn request_interrupt() {
    INTERRUPT.store(true, Ordering::SeqCst);
}

/// Whether an interrupt has been requested (and not cleared).
pub fn interrupt_requested() -> bool {
    INTERRUPT.load(Ordering::Relaxed)
}

/// Forget an interrupt request (a test or an embedding program that runs again).
pub fn clear_interrupt() {
    INTERRUPT.store(false, Ordering::SeqCst);
}

/// The continuum stable increment is re-estimated on the deformed mesh this often.
const DT_REFRESH: u64 = 100;
/// A blow-up: the energy of the model (ETOTAL drift) exceeds this many times all the
/// energy ever put in (initial energy plus external work). An unstable run grows
/// exponentially past any such bound within a few increments. The bound is high because a
/// stable run with a fixed increment close to its limit oscillates with a distorted,
/// bounded amplitude whose apparent energy can exceed the input many times (a mode at
/// omega dt = 1.98 shows about 50 times).
const BLOW_UP: f64 = 1e4;
/// ... in this many consecutive states.
const BLOW_UP_STATES: u32 = 10;

#[derive(Clone, Debug)]
pub struct RunOptions {
    pub out_dir: PathBuf,
    pub job: String,
    pub threads: usize,
    pub quiet: bool,
    /// Safety factor on the element-by-element stable increment (0.9 by default).
    pub safety_factor: f64,
    /// Run a fixed increment (direct user control) above the stable estimate instead of
    /// refusing it.
    pub allow_unstable_increment: bool,
    /// Draw the beams with their sections beside every frame (`<job>_profiles_NNNNN.vtu`,
    /// `output::beam_profiles`).
    pub beam_profiles: bool,
}

impl RunOptions {
    pub fn new(out_dir: PathBuf, job: &str) -> Self {
        RunOptions {
            out_dir,
            job: job.to_string(),
            threads: 1,
            quiet: false,
            safety_factor: 0.9,
            allow_unstable_increment: false,
            beam_profiles: false,
        }
    }
}

/// When to stop a run before its end.
#[derive(Clone, Copy, Debug, Default)]
pub struct RunControl {
    /// Stop once the run has done this many increments (in total): the state returned is
    /// the cut after that increment.
    pub stop_after: Option<u64>,
}

pub struct RunOutcome {
    pub summary: Summary,
    pub engine: Engine,
    pub state: State,
    /// Set when the run stopped early (unstable); what was written is kept.
    pub aborted: Option<RunError>,
    /// True when the run stopped at `RunControl::stop_after` before its end.
    pub stopped: bool,
    /// True when an interrupt stopped it (a restart point was written).
    pub interrupted: bool,
}

/// Run every step of a model and write its results into `opts.out_dir`.
pub fn run(model: Model, opts: &RunOptions) -> Result<RunOutcome, Error> {
    run_with(model, None, opts, RunControl::default())
}

/// Run a model as [`run`] does, stopping early as `control` says.
pub fn run_until(
    model: Model,
    opts: &RunOptions,
    control: RunControl,
) -> Result<RunOutcome, Error> {
    run_with(model, None, opts, control)
}

/// Continue a run from `state` (a run stopped by [`RunControl::stop_after`], possibly
/// written out and read back) on a freshly prepared engine of the same model. Results
/// from the cut on are written into `opts.out_dir`.
pub fn resume(
    model: Model,
    state: State,
    opts: &RunOptions,
    control: RunControl,
) -> Result<RunOutcome, Error> {
    run_with(model, Some((state, None)), opts, control)
}

/// Continue the run of `model` in `opts.out_dir` from its last restart point
/// (`<job>.restart`): the output files are cut back to where they stood at that point and
/// continued, so they end up byte-identical to an uninterrupted run's. A restart point of
/// another model or another railfe version is refused.
pub fn restart(model: Model, opts: &RunOptions, control: RunControl) -> Result<RunOutcome, Error> {
    let path = crate::restart::path(&opts.out_dir, &opts.job);
    let (point, state) = RestartPoint::read(&path, &model)?;
    run_with(model, Some((state, Some(point.outputs))), opts, control)
}

fn run_with(
    model: Model,
    state: Option<(State, Option<OutputMarks>)>,
    opts: &RunOptions,
    control: RunControl,
) -> Result<RunOutcome, Error> {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(opts.threads.max(1))
        .build()
        .map_err(|e| {
            Error::io(
                "starting the thread pool",
                std::io::Error::other(e.to_string()),
            )
        })?;
    pool.install(|| {
        let history_columns = requests::history_columns(&model)?;
        for step in &model.steps {
            requests::field_selection(step, model.is_planar())?;
        }
        let (engine, fresh) = crate::engine::prepare(&model)?;
        let resumed = state.is_some();
        let (state, marks) = state.unwrap_or((fresh, None));
        Runner::new(&model, engine, state, resumed, marks, opts, history_columns)?.run_all(control)
    })
}

/// The increment a run's first step will use and the element that sets it, without
/// running (for `railfe check`).
pub fn first_step_increment(
    engine: &Engine,
    state: &State,
    model: &Model,
    safety: f64,
) -> Option<(f64, StableIncrement)> {
    let step = model.steps.first()?;
    let s = time_increment::elements(
        engine,
        state,
        step.explicit.bulk_viscosity,
        true,
        step.global_damping,
    );
    Some((step.explicit.fixed_increment.unwrap_or(safety * s.dt), s))
}

struct Runner<'a> {
    model: &'a Model,
    engine: Engine,
    state: State,
    ws: Workspace,
    opts: &'a RunOptions,
    /// The state came from a stopped run: its current step is already under way.
    resumed: bool,
    history: HistoryObserver,
    frames: FrameObserver,
    envelope: Envelope,
    /// The frames at the peaks of the `reduce=MAX` history columns (None without such a
    /// column or without field output).
    peaks: Option<PeakFrames>,
    messages: Messages,
    progress: Option<Progress>,
    started: Instant,
    /// The last restart point written by this run (or the one it continued from).
    restart_point: Option<PathBuf>,
    /// Consecutive states whose energy-balance error exceeded [`ENERGY_ERROR_LIMIT`], and
    /// whether the run has said so.
    energy_over: u32,
    energy_warned: bool,
    _lock: OutputLock,
}

/// How a step ended.
enum StepEnd {
    Done,
    Stopped,
    Interrupted,
    Aborted(RunError),
}

impl<'a> Runner<'a> {
    fn new(
        model: &'a Model,
        engine: Engine,
        state: State,
        resumed: bool,
        marks: Option<OutputMarks>,
        opts: &'a RunOptions,
        history_columns: Vec<requests::Column>,
    ) -> Result<Self, Error> {
        if !opts.quiet {
            for w in &engine.warnings {
                eprintln!("railfe: warning: {w}");
            }
        }
        let dir = &opts.out_dir;
        std::fs::create_dir_all(dir)
            .map_err(|e| Error::io(format!("creating {}", dir.display()), e))?;
        let lock = OutputLock::acquire(dir)?;
        let mut messages = Messages::open(dir, &opts.job, marks.is_some())?;
        if marks.is_none() {
            // The deck's warnings (the CLI has shown them) and the prepared model's.
            for w in model.warnings.iter().chain(&engine.warnings) {
                messages.warn(w)?;
            }
            remove_stale_frames(dir, &opts.job)?;
        }
        let mesh = FrameObserver::mesh(&engine, model);
        let mut frames = FrameObserver::create(dir, &opts.job, mesh.clone())?;
        if opts.beam_profiles {
            frames = frames.with_profiles(dir, &opts.job, &engine, model, &mesh)?;
        }
        let every_field = model
            .steps
            .iter()
            .map(|s| requests::field_selection(s, engine.planar))
            .try_fold(FieldSelection::default(), |u, s| {
                s.map(|s| crate::output::frame_data::union(&u, &s))
            })?;
        let mut peaks = PeakFrames::create(
            dir,
            &opts.job,
            &engine,
            mesh.clone(),
            &history_columns,
            &every_field,
            opts.beam_profiles
                .then(|| ProfileMesh::of(&engine, model, &mesh))
                .transpose()
                .map_err(|m| Error::io("drawing the beam profiles", std::io::Error::other(m)))?,
        )?;
        let mut envelope = Envelope::create(dir, &opts.job, mesh)?;
        let history = match &marks {
            Some(m) => {
                frames.resume(&opts.job, m.frames.clone())?;
                envelope.resume(&m.envelope)?;
                if let Some(p) = peaks.as_mut() {
                    p.resume(&m.history_stats)?;
                }
                HistoryObserver::resume(dir, history_columns, m)?
            }
            None => {
                // A fresh run: a restart point left by an earlier run here is stale.
                let _ = std::fs::remove_file(crate::restart::path(dir, &opts.job));
                HistoryObserver::create(dir, history_columns)?
            }
        };
        let restart_point = marks
            .is_some()
            .then(|| crate::restart::path(dir, &opts.job));
        let ws = engine.workspace();
        Ok(Runner {
            model,
            engine,
            state,
            ws,
            opts,
            resumed,
            history,
            frames,
            envelope,
            peaks,
            messages,
            progress: None,
            started: Instant::now(),
            restart_point,
            energy_over: 0,
            energy_warned: false,
            _lock: lock,
        })
    }

    /// Write a restart point at the current cut (between increments): the histories and
    /// the `.pvd` are flushed first, so the point names only what is on disk.
    fn write_restart_point(&mut self, all: &[Schedule]) -> Result<(), Error> {
        self.save_schedules(all);
        self.history.flush()?;
        self.frames.flush()?;
        self.write_peaks()?;
        let (history_bytes, energy_bytes, history_stats) = self.history.marks();
        let marks = OutputMarks {
            history_bytes,
            energy_bytes,
            history_stats,
            frames: self.frames.frames().to_vec(),
            envelope: self.envelope.marks(),
        };
        let path = crate::restart::path(&self.opts.out_dir, &self.opts.job);
        RestartPoint::new(self.model, &self.state, marks).write(&path)?;
        self.restart_point = Some(path);
        Ok(())
    }

    fn run_all(mut self, control: RunControl) -> Result<RunOutcome, Error> {
        let mut aborted = None;
        let mut stopped = false;
        let mut interrupted = false;
        let steps = &self.model.steps;
        while self.state.clock.step < steps.len() {
            let i = self.state.clock.step;
            let step = &steps[i];
            if step.frequency.is_some() {
                self.frequency_step(step)?;
            } else {
                let end = match self.run_step(step, i == 0, control) {
                    Ok(end) => end,
                    Err(e) => {
                        // An I/O error (a full disk) or a deck error found at the step's
                        // start: keep what was written readable (the .pvd names every
                        // complete frame, the CSVs end in whole rows) before reporting it.
                        let _ = self.history.flush();
                        let _ = self.frames.flush();
                        return Err(e);
                    }
                };
                match end {
                    StepEnd::Done => {}
                    StepEnd::Stopped => {
                        stopped = true;
                        break;
                    }
                    StepEnd::Interrupted => {
                        interrupted = true;
                        break;
                    }
                    StepEnd::Aborted(e) => {
                        aborted = Some(e);
                        break;
                    }
                }
            }
            self.state.clock.step += 1;
            self.state.clock.in_step = false;
        }
        self.history.flush()?;
        self.frames.flush()?;
        let warnings = self.messages.count();
        if let Some(p) = self.progress.as_mut() {
            let msg = self.messages.path().display().to_string();
            p.note(&match warnings {
                0 => format!("no warnings ({msg})"),
                1 => format!("1 warning: see {msg}"),
                n => format!("{n} warnings: see {msg}"),
            })?;
        }
        let mut summary = self.summary(aborted.as_ref());
        summary.interrupted = interrupted;
        crate::output::summary::write_summary(&self.opts.out_dir.join("summary.json"), &summary)?;
        Ok(RunOutcome {
            summary,
            engine: self.engine,
            state: self.state,
            aborted,
            stopped,
            interrupted,
        })
    }

    /// A `*Frequency` step: modes about the reference configuration, written beside the
    /// run's other results (frequencies.csv, `<job>_modes.pvd`); the time state is untouched.
    fn frequency_step(&mut self, step: &Step) -> Result<(), Error> {
        let started = Instant::now();
        let modes = crate::steps::frequency::extract(&self.engine, self.model, step)?;
        let table = crate::output::modes::ModeTable {
            frequencies: &modes.frequencies,
            shapes: &modes.shapes,
            rotations: &modes.rotations,
            participation: &modes.participation,
            effective_mass: &modes.effective_mass,
        };
        let files = crate::output::modes::write_modes(
            &self.opts.out_dir,
            &self.opts.job,
            &self.engine.mesh,
            crate::output::parts::CellGroups::of(self.model),
            &table,
        )?;
        for w in &modes.warnings {
            self.warn(w)?;
        }
        if !self.opts.quiet {
            let shown: Vec<String> = modes
                .frequencies
                .iter()
                .take(6)
                .map(|f| format!("{f:.2}"))
                .collect();
            eprintln!(
                "railfe: step '{}': {} modes, first {} Hz",
                step.name,
                modes.frequencies.len(),
                shown.join(", ")
            );
        }
        let st = &mut self.state;
        st.frequencies.extend(modes.frequencies.iter().copied());
        st.mode_files
            .extend(files.iter().map(|p| p.display().to_string()));
        st.steps.push(StepRecord {
            name: step.name.clone(),
            time_period: 0.0,
            increments: 0,
            dt_min: 0.0,
            dt_max: 0.0,
            wall_time_s: started.elapsed().as_secs_f64(),
            added_mass: 0.0,
            dt_set_by: String::new(),
        });
        Ok(())
    }

    /// Set up a step that starts now: its bolts, work nodes, stable increment, output
    /// cursors. Returns the increment or the deck error that stops the run.
    fn start_step(&mut self, step: &Step, setup: &StepSetup, first: bool) -> Result<(), Error> {
        explicit::start_step(
            &self.engine,
            self.model,
            &mut self.state,
            step,
            setup,
            first,
        );
        if let Some(w) = self.velocity_jumps(step, setup) {
            self.warn(&w)?;
        }
        let scaling = crate::steps::mass_scaling::start_step(&self.engine, &mut self.state, step);
        if !self.opts.quiet {
            for line in scaling.describe(&step.name, self.engine.total_mass()) {
                eprintln!("railfe: {line}");
            }
        }
        let bulk = step.explicit.bulk_viscosity;
        let controlling =
            time_increment::elements(&self.engine, &self.state, bulk, true, step.global_damping);
        let plan = crate::preflight::step_increment(
            step,
            controlling,
            self.opts.safety_factor,
            self.opts.allow_unstable_increment,
        )?;
        let dt_stable = plan.dt;
        let at = controlling
            .element
            .map(|e| self.engine.mesh.describe_element(e))
            .unwrap_or_else(|| "no element".into());
        self.state.clock.dt_set_by = if plan.fixed {
            "*Dynamic, direct user control".to_string()
        } else {
            at.clone()
        };
        if !self.opts.quiet {
            let how = if plan.fixed {
                "fixed by *Dynamic, direct user control".to_string()
            } else {
                format!("element-by-element estimate x {}", self.opts.safety_factor)
            };
            eprintln!(
                "railfe: step {}: time increment {dt_stable:.4e} s ({how}; stable estimate {:.4e} s set by {at})",
                step.name, controlling.dt
            );
        }
        for w in &plan.warnings {
            self.warn(w)?;
        }
        let structural =
            time_increment::elements(&self.engine, &self.state, bulk, false, step.global_damping);
        let c = &mut self.state.clock;
        c.in_step = true;
        c.dt_stable = dt_stable;
        c.dt_structural = structural.dt;
        c.t = 0.0;
        c.step_increments = 0;
        c.step_dt_min = f64::INFINITY;
        c.step_dt_max = 0.0;
        c.next_output = vec![0.0; schedules(step).len()];
        Ok(())
    }

    fn run_step(
        &mut self,
        step: &Step,
        first: bool,
        control: RunControl,
    ) -> Result<StepEnd, Error> {
        let period = step.explicit.time_period;
        // A resumed step keeps the displacements its ramps started from.
        let starts = self.state.clock.in_step.then(|| self.state.clock.clone());
        let setup = match StepSetup::new(self.model, &self.engine, &self.state, step, None)? {
            Ok(s) => s,
            Err(e) => return Ok(StepEnd::Aborted(e)),
        };
        let mut setup = setup;
        match starts {
            Some(clock) => {
                for (c, &u0) in setup
                    .motion
                    .constraints
                    .list
                    .iter_mut()
                    .zip(&clock.constraint_start)
                {
                    c.start = u0;
                }
            }
            None => {
                self.start_step(step, &setup, first)?;
                self.envelope
                    .start_step(step.field_outputs.iter().any(|f| f.envelope));
                self.state.clock.constraint_start = setup
                    .motion
                    .constraints
                    .list
                    .iter()
                    .map(|c| c.start)
                    .collect();
            }
        }
        self.frames.selection = requests::field_selection(step, self.engine.planar)?;
        let mut all: Vec<Schedule> = schedules(step)
            .into_iter()
            .map(|i| Schedule::new(i, period))
            .collect();
        for (s, &next) in all.iter_mut().zip(&self.state.clock.next_output) {
            s.next_time = next;
        }
        let n_field = step.field_outputs.len();
        let mut progress = match self.progress.take() {
            Some(p) => p.next_step(&step.name, period)?,
            None => {
                let sta = self.opts.out_dir.join(format!("{}.sta", self.opts.job));
                let run_period: f64 = self
                    .model
                    .steps
                    .iter()
                    .filter(|s| s.frequency.is_none())
                    .map(|s| s.explicit.time_period)
                    .sum();
                Progress::new(&sta, &step.name, period, self.opts.quiet)?
                    .with_run_period(run_period)
            }
        };
        let step_start = Instant::now();
        let elements = self.engine.active_element_count() as f64;
        let bulk = step.explicit.bulk_viscosity;
        let fixed = step.explicit.fixed_increment.is_some();
        let result = loop {
            let clock = &self.state.clock;
            let (t, t0, inc) = (clock.t, clock.step_start, clock.step_increments);
            if control.stop_after.is_some_and(|n| clock.increments >= n) && !self.resumed {
                self.progress = Some(progress);
                self.save_schedules(&all);
                return Ok(StepEnd::Stopped);
            }
            if !self.resumed {
                // The cut after an increment: where restart points are taken.
                if interrupt_requested() {
                    self.write_restart_point(&all)?;
                    progress.finish(&format!(
                        "interrupted at t = {:e} (step {}, increment {}): restart point {}",
                        t0 + t,
                        step.name,
                        inc,
                        crate::restart::path(&self.opts.out_dir, &self.opts.job).display()
                    ))?;
                    self.progress = Some(progress);
                    return Ok(StepEnd::Interrupted);
                }
                if restart_due(step.restart, period, inc, t, self.state.clock.dt_prev) {
                    self.write_restart_point(&all)?;
                }
            }
            self.resumed = false;
            let remaining = period - t;
            let last = remaining <= 1e-12 * period.max(f64::MIN_POSITIVE);
            let dt = if last {
                0.0
            } else {
                self.increment_now(fixed)
                    .min(step.explicit.max_increment.unwrap_or(f64::INFINITY))
                    .min(remaining)
            };
            let snapshot = explicit::accelerations(
                &self.engine,
                &mut self.state,
                &mut self.ws,
                &setup,
                t,
                t0,
                dt,
            );
            let err = self.balance(&snapshot);
            self.watch_energy_error(step, err, t0 + t, inc)?;
            let mut write_history = false;
            let mut write_field = false;
            for (k, s) in all.iter_mut().enumerate() {
                let due = s.due(t, inc, last);
                if k < n_field {
                    write_field |= due;
                } else {
                    write_history |= due;
                }
            }
            // A later step's t = 0 is the previous step's end, already written.
            let repeat = !first && inc == 0;
            if (write_history || write_field) && !repeat {
                explicit::output_velocities(&mut self.state);
                let view = View {
                    engine: &self.engine,
                    state: &self.state,
                    energy: &snapshot,
                    time: t0 + t,
                };
                if write_history {
                    self.history.observe(&view)?;
                    if let Some(p) = self.peaks.as_mut() {
                        p.sample(&view, self.history.row());
                    }
                }
                if write_field {
                    self.frames.observe(&view)?;
                }
            }
            if self.envelope.active {
                self.envelope.sample(&View {
                    engine: &self.engine,
                    state: &self.state,
                    energy: &snapshot,
                    time: t0 + t,
                });
            }
            let dt_shown = if last { self.state.clock.dt_prev } else { dt };
            progress.update(t, inc, dt_shown, err)?;
            if let Some(e) = self.check_stability(step, t0 + t, &snapshot, inc) {
                self.history.flush()?;
                self.envelope.finish_step(t0 + t)?;
                self.write_peaks()?;
                progress.finish(&format!("aborted: {e}"))?;
                break StepEnd::Aborted(e);
            }
            // Accept the energies of the state at t_n.
            self.state.balance.energy = snapshot;
            if last {
                // The energies at the step's end are final; the velocities are not (the
                // next step starts from v^{n-1/2} with its own loads).
                self.envelope.finish_step(t0 + t)?;
                self.write_peaks()?;
                break StepEnd::Done;
            }
            explicit::ramp_bolts(&self.engine, &mut self.state, &setup, t + dt, t0 + t + dt);
            let refresh = (inc + 1).is_multiple_of(DT_REFRESH) && !fixed;
            let c = explicit::advance(
                &self.engine,
                &mut self.state,
                &mut self.ws,
                dt,
                bulk,
                refresh,
            );
            let clock = &mut self.state.clock;
            clock.increments += 1;
            clock.element_cycles += elements;
            clock.step_increments += 1;
            clock.t += dt;
            clock.dt_prev = dt;
            clock.step_dt_min = clock.step_dt_min.min(dt);
            clock.step_dt_max = clock.step_dt_max.max(dt);
            if refresh {
                if c.dt <= 0.0 || !c.dt.is_finite() && c.element.is_some() {
                    let time = t0 + clock.t;
                    break StepEnd::Aborted(self.inverted(step, time, c.element));
                }
                let structural = StableIncrement {
                    dt: clock.dt_structural,
                    element: None,
                };
                let alpha = time_increment::damping_alpha(&self.engine, step.global_damping);
                let c = StableIncrement {
                    dt: time_increment::damped(c.dt, alpha),
                    ..c
                };
                clock.dt_stable = self.opts.safety_factor * c.min(structural).dt;
            }
            let step_increments = self.state.clock.step_increments;
            if crate::steps::mass_scaling::update(
                &self.engine,
                &mut self.state,
                step,
                step_increments,
            ) && !fixed
            {
                let c = time_increment::elements(
                    &self.engine,
                    &self.state,
                    bulk,
                    true,
                    step.global_damping,
                );
                self.state.clock.dt_stable = self.opts.safety_factor * c.dt;
            }
            if self.state.clock.step_increments.is_multiple_of(256) {
                self.history.flush()?;
            }
        };
        let added_mass = crate::steps::mass_scaling::added_now(&self.engine, &self.state);
        let clock = &mut self.state.clock;
        clock.dt_min = clock.dt_min.min(clock.step_dt_min);
        clock.dt_max = clock.dt_max.max(clock.step_dt_max);
        if matches!(result, StepEnd::Done) {
            progress.finish(&format!(
                "step {} done: {} increments",
                step.name, clock.step_increments
            ))?;
        }
        self.progress = Some(progress);
        self.state.steps.push(StepRecord {
            name: step.name.clone(),
            time_period: period,
            increments: clock.step_increments,
            dt_min: if clock.step_dt_min.is_finite() {
                clock.step_dt_min
            } else {
                0.0
            },
            dt_max: clock.step_dt_max,
            wall_time_s: step_start.elapsed().as_secs_f64(),
            added_mass,
            dt_set_by: clock.dt_set_by.clone(),
        });
        // The next step starts where this one ended.
        clock.step_start += clock.t;
        clock.t = 0.0;
        Ok(result)
    }

    /// Write the peak frames whose column reached a new peak since they were written.
    fn write_peaks(&mut self) -> Result<(), Error> {
        match self.peaks.as_mut() {
            Some(p) => p.write(),
            None => Ok(()),
        }
    }

    fn save_schedules(&mut self, all: &[Schedule]) {
        self.state.clock.next_output = all.iter().map(|s| s.next_time).collect();
    }

    /// The increment now: the elements' stable increment, combined with the contact's.
    /// Contact stiffness changes with the contact state (Hertz stiffens as it closes): its
    /// limit is taken every increment. A contact spring acts on nodes that their elements
    /// already load, so the squared frequencies add: the combined limit is
    /// 1 / sqrt(1/dt_e^2 + 1/dt_c^2) (conservative: it assumes the fastest element and the
    /// stiffest contact share a node).
    fn increment_now(&self, fixed: bool) -> f64 {
        let dt_stable = self.state.clock.dt_stable;
        let e = &self.engine;
        if e.contact.is_empty() || fixed {
            return dt_stable;
        }
        let dt_c = self.opts.safety_factor
            * crate::contact::coupling::stable_increment(&e.contact, &self.state.contact, &|n| {
                time_increment::lumped_node_mass(e, &self.state, n)
            });
        if dt_c.is_finite() {
            1.0 / (dt_stable.powi(-2) + dt_c.powi(-2)).sqrt()
        } else {
            dt_stable
        }
    }

    /// Book the state's energies in the running balance; returns the balance error now.
    fn balance(&mut self, snapshot: &Energy) -> f64 {
        let b = &mut self.state.balance;
        b.scale = b.scale.max(snapshot.scale());
        let err = snapshot.balance_error(b.etotal0.unwrap_or(snapshot.etotal()), b.scale);
        if b.etotal0.is_none() {
            b.etotal0 = Some(snapshot.etotal());
        }
        b.max_drift = b
            .max_drift
            .max((snapshot.etotal() - b.etotal0.unwrap_or(0.0)).abs());
        err
    }

    /// Warn once, loudly, when the energy-balance error stays above the limit.
    fn watch_energy_error(
        &mut self,
        step: &Step,
        err: f64,
        time: f64,
        inc: u64,
    ) -> Result<(), Error> {
        if err > ENERGY_ERROR_LIMIT && err.is_finite() {
            self.energy_over += 1;
        } else {
            self.energy_over = 0;
        }
        if self.energy_over >= BLOW_UP_STATES && !self.energy_warned {
            self.energy_warned = true;
            let message = format!(
                "ENERGY BALANCE ERROR {:.1} % (over {:.0} %) in step {} at t = {time:.6e} s, increment {inc}: the results are not trustworthy; look for a time increment above the stable limit (damping, fixed increments), a blow-up starting, or loads and contacts the balance cannot see",
                100.0 * err,
                100.0 * ENERGY_ERROR_LIMIT,
                step.name
            );
            // Shown even with --quiet: it is the one line a user must not miss.
            if self.opts.quiet {
                eprintln!("railfe: warning: {message}");
            }
            self.warn(&message)?;
        }
        Ok(())
    }

    /// Show a warning (unless quiet) and record it in `<job>.msg`.
    fn warn(&mut self, message: &str) -> Result<(), Error> {
        if !self.opts.quiet {
            eprintln!("railfe: warning: {message}");
        }
        self.messages.warn(message)
    }

    /// A velocity boundary without an amplitude that differs from the dof's velocity at the
    /// step start sets it at once: an impulsive start, whose reaction work the energy
    /// balance books as twice the kinetic energy it gives. Say so, once per step.
    fn velocity_jumps(&self, step: &Step, setup: &StepSetup) -> Option<String> {
        let st = &self.state.nodal;
        let jumps: Vec<_> = setup
            .motion
            .constraints
            .list
            .iter()
            .filter(|c| c.kind == crate::model::BoundaryKind::Velocity && c.amplitude.is_none())
            .filter_map(|c| {
                let (n, d) = (c.node as usize, c.dof as usize);
                let now = if d < 3 { st.v[n][d] } else { st.vr[n][d - 3] };
                ((c.value - now).abs() > 1e-12 * c.value.abs().max(1.0)).then_some((c, now))
            })
            .collect();
        jumps.first().map(|(c, now)| {
            format!(
                "step {}: {} prescribed velocit{} jump at the step start (node {} dof {} from {now:.4e} to {}): give the *Boundary an amplitude to start smoothly; the energy balance counts the impulse",
                step.name,
                jumps.len(),
                if jumps.len() == 1 { "y" } else { "ies" },
                self.engine.mesh.node_name(c.node as usize),
                c.dof + 1,
                c.value
            )
        })
    }

    fn check_stability(
        &mut self,
        step: &Step,
        time: f64,
        energy: &Energy,
        inc: u64,
    ) -> Option<RunError> {
        let e = &self.engine;
        let b = &mut self.state.balance;
        let finite = energy.values().iter().all(|v| v.is_finite());
        let e0 = b.etotal0.unwrap_or(0.0);
        let drift = (energy.etotal() - e0).abs();
        // The work of an increment is counted one state after the kinetic energy it
        // produces, so at the very start of a loading the drift can exceed the (still zero)
        // input for a state or two: a blow-up must persist.
        if drift > BLOW_UP * (e0.abs() + energy.allwk.abs()) {
            b.blow_up_states += 1;
        } else {
            b.blow_up_states = 0;
        }
        let blow_up = b.blow_up_states >= BLOW_UP_STATES;
        if finite && !blow_up {
            return None;
        }
        let st = &self.state.nodal;
        let bad_node = (0..e.node_count()).find(|&n| {
            (0..3).any(|d| {
                !st.u[n][d].is_finite() || !st.f_int[n][d].is_finite() || !st.v[n][d].is_finite()
            })
        });
        let node = bad_node.unwrap_or_else(|| {
            (0..e.node_count())
                .max_by(|&a, &b| {
                    crate::geom::norm(st.v_out[a]).total_cmp(&crate::geom::norm(st.v_out[b]))
                })
                .unwrap_or(0)
        });
        let element =
            (0..e.element_count()).find(|&el| e.mesh.element_nodes(el).contains(&(node as u32)));
        let location = match element {
            Some(el) => format!(
                "node {} (element {}, {})",
                e.mesh.node_name(node),
                e.mesh.element_name(el),
                e.mesh.element_type[el].name()
            ),
            None => format!("node {}", e.mesh.node_name(node)),
        };
        let message = if finite {
            format!(
                "the energy grew to {:.4e} J, over {BLOW_UP} times the {:.4e} J ever put in: the solution is blowing up; check the time increment (fixed increment too large?), material constants and boundary conditions",
                drift,
                e0.abs() + energy.allwk.abs()
            )
        } else {
            "a value became NaN or infinite: the solution went unstable; check the time increment, material constants, and badly shaped elements near this node".to_string()
        };
        Some(RunError {
            step: step.name.clone(),
            time,
            increment: inc,
            location,
            message,
        })
    }

    fn inverted(&self, step: &Step, time: f64, element: Option<usize>) -> RunError {
        RunError {
            step: step.name.clone(),
            time,
            increment: self.state.clock.increments,
            location: element
                .map(|e| self.engine.mesh.describe_element(e))
                .unwrap_or_default(),
            message: "an element became inverted (negative volume): excessive distortion".into(),
        }
    }

    fn summary(&self, aborted: Option<&RunError>) -> Summary {
        let m = self.model;
        let e = &self.engine;
        let clock = &self.state.clock;
        let wall = self.started.elapsed().as_secs_f64();
        let mut by_type = std::collections::BTreeMap::new();
        for el in &m.elements {
            *by_type.entry(el.etype.name().to_string()).or_insert(0usize) += 1;
        }
        let dofs = (0..e.node_count())
            .map(|n| {
                let t = if e.mass[n] > 0.0 || e.rigid_of_node[n].is_some() {
                    if e.planar {
                        2
                    } else {
                        3
                    }
                } else {
                    0
                };
                t + e.inertia[n].iter().filter(|&&j| j > 0.0).count()
            })
            .sum();
        let cycles = clock.element_cycles;
        let b = &self.state.balance;
        Summary {
            job: self.opts.job.clone(),
            deck: m.file.clone(),
            railfe_version: env!("CARGO_PKG_VERSION").to_string(),
            nodes: m.nodes.len(),
            elements: m.elements.len(),
            elements_by_type: by_type,
            dofs,
            threads: self.opts.threads.max(1),
            steps: self
                .state
                .steps
                .iter()
                .map(|s| StepSummary {
                    name: s.name.clone(),
                    time_period: s.time_period,
                    increments: s.increments,
                    dt_min: s.dt_min,
                    dt_max: s.dt_max,
                    wall_time_s: s.wall_time_s,
                    added_mass_kg: s.added_mass,
                    dt_set_by: s.dt_set_by.clone(),
                })
                .collect(),
            increments: clock.increments,
            // A step stopped part-way (interrupted, aborted) has its range in the step's
            // running figures only.
            dt_min: if clock.dt_min.min(clock.step_dt_min).is_finite() {
                clock.dt_min.min(clock.step_dt_min)
            } else {
                0.0
            },
            dt_max: clock.dt_max.max(clock.step_dt_max),
            wall_time_s: wall,
            element_cycles_per_second: if wall > 0.0 { cycles / wall } else { 0.0 },
            envelope_ns_per_element_increment: self.envelope.ns_per_element_sample(),
            ns_per_element_increment: if cycles > 0.0 {
                1e9 * wall / cycles
            } else {
                0.0
            },
            max_energy_error: if b.scale > 0.0 {
                b.max_drift / b.scale
            } else {
                0.0
            },
            aborted: aborted.map(|e| e.to_string()),
            interrupted: false,
            history: self.history.stats().to_vec(),
            energy_final: Energy::NAMES
                .iter()
                .map(|n| (n.to_string(), b.energy.get(n).unwrap_or(0.0)))
                .collect(),
            contact: (!e.contact.is_empty()).then(|| crate::output::summary::ContactSummary {
                pairs: crate::contact::coupling::pair_names(&e.contact).len(),
                search_builds: crate::contact::coupling::search_rebuilds(&self.state.contact),
                wall_time_s: self.ws.contact_seconds,
            }),
            files: Files {
                pvd: (!self.frames.frames().is_empty())
                    .then(|| self.frames.pvd_path().display().to_string()),
                envelope_pvd: self.envelope.pvd_path().map(|p| p.display().to_string()),
                peaks_pvd: self
                    .peaks
                    .as_ref()
                    .and_then(|p| p.pvd_path())
                    .map(|p| p.display().to_string()),
                profiles_pvd: (!self.frames.frames().is_empty())
                    .then(|| self.frames.profiles_pvd_path())
                    .flatten()
                    .map(|p| p.display().to_string()),
                restart: self.restart_point.as_ref().map(|p| p.display().to_string()),
                history_csv: Some(self.history.history_path().display().to_string()),
                energy_csv: Some(self.history.energy_path().display().to_string()),
                sta: self
                    .opts
                    .out_dir
                    .join(format!("{}.sta", self.opts.job))
                    .display()
                    .to_string(),
                msg: Some(self.messages.path().display().to_string()),
                plots: Vec::new(),
                modes: self.state.mode_files.clone(),
            },
            frequencies: self.state.frequencies.clone(),
        }
    }
}

/// Remove the frames an earlier run of `job` left in `dir` (`<job>_NNNNN.vtu`,
/// `<job>_envelope_NNNNN.vtu`, `<job>_modes_NNNNN.vtu` and their `.pvd`s), so that a
/// rerun with fewer frames leaves none of the old ones beside its own. Other jobs' files
/// (another name, or a name with more after the job's) are kept.
fn remove_stale_frames(dir: &Path, job: &str) -> Result<(), Error> {
    let entries = match std::fs::read_dir(dir) {
        Ok(e) => e,
        Err(e) => return Err(Error::io(format!("listing {}", dir.display()), e)),
    };
    for entry in entries.flatten() {
        let name = entry.file_name();
        let Some(name) = name.to_str() else { continue };
        if is_frame_of(name, job) {
            let path = entry.path();
            std::fs::remove_file(&path)
                .map_err(|e| Error::io(format!("removing the stale {}", path.display()), e))?;
        }
    }
    Ok(())
}

/// `<job>[_envelope|_mode|_profiles]_<digits>.vtu`, `<job>_peak_<column>.vtu` or
/// `<job>[_envelope|_modes|_profiles|_peaks].pvd`.
fn is_frame_of(name: &str, job: &str) -> bool {
    let Some(rest) = name.strip_prefix(job) else {
        return false;
    };
    let pvds = [
        ".pvd",
        "_envelope.pvd",
        "_modes.pvd",
        "_profiles.pvd",
        "_peaks.pvd",
        "_peaks_profiles.pvd",
    ];
    if pvds.contains(&rest) {
        return true;
    }
    if rest.starts_with("_peak_") && rest.ends_with(".vtu") {
        return true;
    }
    let rest = ["_envelope", "_mode", "_profiles"]
        .iter()
        .find_map(|s| rest.strip_prefix(s))
        .unwrap_or(rest);
    rest.strip_prefix('_')
        .and_then(|r| r.strip_suffix(".vtu"))
        .is_some_and(|d| !d.is_empty() && d.bytes().all(|b| b.is_ascii_digit()))
}

/// Whether a restart point is due at the cut after increment `inc` of a step (at step time
/// `t`, after an increment of `dt_prev`).
fn restart_due(request: RestartRequest, period: f64, inc: u64, t: f64, dt_prev: f64) -> bool {
    if inc == 0 {
        return false;
    }
    match request {
        RestartRequest::None => false,
        RestartRequest::EveryIncrements(n) => n > 0 && inc.is_multiple_of(n),
        RestartRequest::Intervals(n) => crate::restart::interval_due(period, n, t - dt_prev, t),
    }
}

/// The output intervals of a step: field outputs first, then history outputs (energy.csv
/// is always written: 200 points per step when no history output is requested).
fn schedules(step: &Step) -> Vec<OutputInterval> {
    let mut all: Vec<OutputInterval> = step.field_outputs.iter().map(|f| f.interval).collect();
    all.extend(step.history_outputs.iter().map(|h| h.interval));
    if step.history_outputs.is_empty() {
        all.push(OutputInterval::NumberInterval(200));
    }
    all
}

#[cfg(test)]
mod stale_frame_tests {
    use super::is_frame_of;

    #[test]
    fn only_the_jobs_own_frames_are_stale() {
        for name in [
            "job.pvd",
            "job_00000.vtu",
            "job_12345678.vtu",
            "job_envelope.pvd",
            "job_envelope_00002.vtu",
            "job_modes.pvd",
            "job_mode_00001.vtu",
            "job_profiles.pvd",
            "job_profiles_00003.vtu",
            "job_peaks.pvd",
            "job_peak_MISES_max_JOINTBAR.vtu",
            "job_peaks_profiles.pvd",
            "job_peak_MISES_max_JOINTBAR_profiles.vtu",
        ] {
            assert!(is_frame_of(name, "job"), "{name}");
        }
        for name in [
            "job.inp",
            "job.sta",
            "job_b_00000.vtu",
            "job_b.pvd",
            "jobs_00000.vtu",
            "job_.vtu",
            "job_0001a.vtu",
            "other_00000.vtu",
            "history.csv",
        ] {
            assert!(!is_frame_of(name, "job"), "{name}");
        }
    }
}
