//! Everything a run checks before its first increment, without running: the output
//! requests, the prepared engine, each step's boundary conditions and loads, each
//! explicit step's time increment, each `*Frequency` step's factorisation. `railfe check`
//! is this, so a deck that passes `check` starts under `run`.
//!
//! The increment policy ([`step_increment`]) is shared with the run: a fixed increment
//! (`direct user control`) above the element-by-element stable estimate is an error unless
//! the user allows it (a pulse can fall between such increments and a run end with every
//! result zero), and a step that needs more than [`MANY_INCREMENTS`] increments is named.

use crate::engine::time_increment::{self, StableIncrement};
use crate::engine::Engine;
use crate::error::{DeckError, Error};
use crate::model::{Model, Step};
use crate::output::requests;
use crate::state::State;
use crate::steps::explicit::StepSetup;

/// A step needing more increments than this is worth a word before it starts: at
/// 100 ns per element-increment, 1e8 increments of a 1000-element model take three hours.
pub const MANY_INCREMENTS: f64 = 1e8;

/// How many of the smallest elements `check` names per step.
pub const SMALLEST: usize = 5;

/// The time increment a step will start with.
#[derive(Clone, Debug)]
pub struct StepIncrement {
    /// The increment used: the fixed one, or the safety factor times the estimate.
    pub dt: f64,
    /// The element-by-element stable estimate and the element that sets it.
    pub stable: StableIncrement,
    /// True when `*Dynamic, Explicit, direct user control` fixes the increment.
    pub fixed: bool,
    /// About how many increments the step takes at `dt`.
    pub increments: f64,
    /// The elements with the smallest stable increments (model index, increment),
    /// smallest first; filled by [`check`].
    pub smallest: Vec<(usize, f64)>,
    /// What the user should know before the step starts.
    pub warnings: Vec<String>,
    /// What mass scaling does at the step start (filled by [`check`]).
    pub mass_scaling: Vec<String>,
}

/// The increment policy of an explicit step, given its stable estimate now: refuses an
/// increment that is not finite and positive, and a fixed increment above the stable
/// estimate unless `allow_unstable` (the `--allow-unstable-increment` of the CLI).
pub fn step_increment(
    step: &Step,
    stable: StableIncrement,
    safety: f64,
    allow_unstable: bool,
) -> Result<StepIncrement, DeckError> {
    let refuse = |message: String| DeckError::new(step.origin.clone(), Some("*Dynamic"), message);
    let fixed = step.explicit.fixed_increment;
    // The 4th field of the data line caps the automatic increment (ABAQUS: "maximum
    // time increment allowed"); a fixed increment is used as given.
    let dt = fixed.unwrap_or_else(|| {
        (safety * stable.dt).min(step.explicit.max_increment.unwrap_or(f64::INFINITY))
    });
    if !dt.is_finite() {
        return Err(refuse(
            "no element limits the stable time increment (the model has only rigid bodies, point masses or contacts): give the increment with *Dynamic, Explicit, direct user control".into(),
        ));
    }
    if dt <= 0.0 {
        return Err(refuse(format!(
            "the stable time increment is {dt:.4e} s: an element has no size or no mass"
        )));
    }
    let mut warnings = Vec::new();
    if fixed.is_some() && stable.dt.is_finite() {
        let ratio = dt / stable.dt;
        if ratio > 1.0 && !allow_unstable {
            return Err(refuse(format!(
                "the fixed increment {dt:.4e} s (direct user control) is {ratio:.3} times the stable estimate {:.4e} s: the run would be unstable or step over the loading (give a smaller increment, drop direct user control, or pass --allow-unstable-increment)",
                stable.dt
            )));
        }
        if ratio > safety {
            warnings.push(format!(
                "step {}: the fixed increment {dt:.4e} s is {ratio:.3} times the stable estimate {:.4e} s (above the safety factor {safety})",
                step.name, stable.dt
            ));
        }
    }
    let increments = (step.explicit.time_period / dt).ceil();
    if increments > MANY_INCREMENTS {
        warnings.push(format!(
            "step {}: about {increments:.3e} increments of {dt:.4e} s for a step time of {} s (more than {MANY_INCREMENTS:e}: check the step time and the smallest elements)",
            step.name, step.explicit.time_period
        ));
    }
    Ok(StepIncrement {
        dt,
        stable,
        fixed: fixed.is_some(),
        increments,
        smallest: Vec::new(),
        warnings,
        mass_scaling: Vec::new(),
    })
}

/// What [`check`] found: the prepared engine and, per step, its increment (explicit
/// steps) or `None` (frequency steps, whose operator factorised).
pub struct Preflight {
    pub engine: Engine,
    pub state: State,
    pub steps: Vec<Option<StepIncrement>>,
}

/// Run every check a run makes before its first increment, on the model's initial state
/// (a later step's increment is estimated on the reference configuration; the run takes
/// it again on the deformed one).
pub fn check(model: &Model, safety: f64, allow_unstable: bool) -> Result<Preflight, Error> {
    requests::history_columns(model)?;
    for step in &model.steps {
        requests::field_selection(step, model.is_planar())?;
    }
    let (engine, mut state) = crate::engine::prepare(model)?;
    let mut steps = Vec::with_capacity(model.steps.len());
    for step in &model.steps {
        if step.frequency.is_some() {
            crate::steps::frequency::factorise(&engine, model, step)?;
            steps.push(None);
            continue;
        }
        if let Err(e) = StepSetup::new(model, &engine, &state, step, None)? {
            return Err(e.into());
        }
        // The step's mass scaling, as the run sets it up at the step start (on the
        // reference configuration here).
        let scaling = crate::steps::mass_scaling::start_step(&engine, &mut state, step);
        let bulk = step.explicit.bulk_viscosity;
        let stable = time_increment::elements(&engine, &state, bulk, true, step.global_damping);
        let mut plan = step_increment(step, stable, safety, allow_unstable)?;
        plan.mass_scaling = scaling.describe(&step.name, engine.total_mass());
        plan.smallest = time_increment::smallest(&engine, &state, bulk, SMALLEST);
        steps.push(Some(plan));
    }
    Ok(Preflight {
        engine,
        state,
        steps,
    })
}
