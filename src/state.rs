//! Everything that evolves during a run, in one place, and nothing else.
//!
//! The prepared engine (`engine::Engine`) is immutable; a step reads it and changes only
//! a `State` (and scratch buffers that can be rebuilt at any time). So a run stopped after
//! any increment can be written out (`State` derives `Serialize`/`Deserialize`), read back
//! onto a freshly prepared engine and continued to the same bits: restart takes the same
//! path as a fresh start. Caches that can be rebuilt (geometry, gather maps, contact search
//! grids) are not here.
//!
//! The cut of an increment (see `steps::explicit`): the state holds positions and internal
//! forces at t_{n+1} and the half-step velocities v^{n+1/2}; the next increment starts by
//! computing the accelerations at t_{n+1}.

use crate::energy::Energy;
use serde::{Deserialize, Serialize};

/// Nodal state of the whole model: translations and rotations at integer time n, half-step
/// velocities v^{n-1/2}, accelerations a^n, forces.
#[derive(Clone, Debug, Default, Serialize, Deserialize)]
pub struct NodalState {
    pub u: Vec<[f64; 3]>,
    pub ur: Vec<[f64; 3]>,
    pub v: Vec<[f64; 3]>,
    pub vr: Vec<[f64; 3]>,
    pub a: Vec<[f64; 3]>,
    pub ar: Vec<[f64; 3]>,
    /// Increment u^{n+1} - u^n of the last position update.
    pub du: Vec<[f64; 3]>,
    pub dur: Vec<[f64; 3]>,
    /// Internal forces and moments at n.
    pub f_int: Vec<[f64; 3]>,
    pub m_int: Vec<[f64; 3]>,
    /// External loads at n.
    pub f_ext: Vec<[f64; 3]>,
    pub m_ext: Vec<[f64; 3]>,
    /// Reaction forces and moments at prescribed dofs (zero elsewhere).
    pub rf: Vec<[f64; 3]>,
    pub rm: Vec<[f64; 3]>,
    /// Velocities at integer time n (mean of the half-step velocities), for output.
    pub v_out: Vec<[f64; 3]>,
    pub vr_out: Vec<[f64; 3]>,
}

impl NodalState {
    pub fn new(n: usize) -> Self {
        let z = vec![[0.0; 3]; n];
        NodalState {
            u: z.clone(),
            ur: z.clone(),
            v: z.clone(),
            vr: z.clone(),
            a: z.clone(),
            ar: z.clone(),
            du: z.clone(),
            dur: z.clone(),
            f_int: z.clone(),
            m_int: z.clone(),
            f_ext: z.clone(),
            m_ext: z.clone(),
            rf: z.clone(),
            rm: z.clone(),
            v_out: z.clone(),
            vr_out: z,
        }
    }
}

/// The running energy balance: the committed energies at the last state and what the
/// balance check has seen so far.
#[derive(Clone, Copy, Debug, Default, Serialize, Deserialize)]
pub struct EnergyBalance {
    /// Energies at the last committed state t_n.
    pub energy: Energy,
    /// ETOTAL of the first state of the run.
    pub etotal0: Option<f64>,
    /// Largest |ETOTAL - ETOTAL_0| and largest energy in play over the run: their ratio is
    /// the run's energy-balance error.
    pub max_drift: f64,
    pub scale: f64,
    /// Consecutive states whose drift exceeded the blow-up bound.
    pub blow_up_states: u32,
}

/// The external work bookkeeping of the current step: the nodes where work is done and
/// their applied force (loads + reactions) at the last committed state, for the ALLWK
/// trapezoid.
#[derive(Clone, Debug, Default, Serialize, Deserialize)]
pub struct Work {
    pub nodes: Vec<u32>,
    pub force: Vec<[f64; 3]>,
    pub moment: Vec<[f64; 3]>,
    /// True for the first state of a step after the first: its work and damping up to t_n
    /// were accounted by the last state of the previous step.
    pub at_step_start: bool,
}

/// Where the run is in time.
#[derive(Clone, Debug, Default, Serialize, Deserialize)]
pub struct Clock {
    /// Index of the step being run (or about to start).
    pub step: usize,
    /// True once the current step has started (its loads, bolts and work nodes are set).
    pub in_step: bool,
    /// Total time at the start of the current step, and step time now.
    pub step_start: f64,
    pub t: f64,
    /// Increments of the current step, of the whole run.
    pub step_increments: u64,
    pub increments: u64,
    /// The last increment (dt_{n-1/2}) and the step's current stable increment.
    pub dt_prev: f64,
    pub dt_stable: f64,
    /// The limit of the elements whose stable increment does not change in a step
    /// (beams, connectors), taken at the step start.
    pub dt_structural: f64,
    /// What set the step's stable increment at its start ("element E12 (C3D8R)", or how
    /// the increment was fixed), for the summary.
    #[serde(default)]
    pub dt_set_by: String,
    pub step_dt_min: f64,
    pub step_dt_max: f64,
    pub dt_min: f64,
    pub dt_max: f64,
    /// Element updates done (elements x increments).
    pub element_cycles: f64,
    /// Next output time of each schedule of the current step (field outputs first, then
    /// history outputs), for time-based intervals.
    pub next_output: Vec<f64>,
    /// The displacement each prescribed dof of the current step had at the step start
    /// (displacement boundaries ramp from it), in the step's constraint order.
    pub constraint_start: Vec<f64>,
}

/// A finished step, for the summary.
#[derive(Clone, Debug, Default, Serialize, Deserialize)]
pub struct StepRecord {
    pub name: String,
    pub time_period: f64,
    pub increments: u64,
    pub dt_min: f64,
    pub dt_max: f64,
    pub wall_time_s: f64,
    /// Mass that mass scaling had added at the step's end (kg; 0 without it).
    #[serde(default)]
    pub added_mass: f64,
    /// What set the step's stable increment (`Clock::dt_set_by`).
    #[serde(default)]
    pub dt_set_by: String,
}

/// The whole evolving state of a run.
#[derive(Clone, Debug, Default, Serialize, Deserialize)]
pub struct State {
    pub nodal: NodalState,
    /// Each element block's states, as the block lays them out (`engine::block`).
    pub blocks: Vec<Vec<f64>>,
    /// Current rotation (reference -> current) of each rigid body.
    pub rigid_rotation: Vec<[[f64; 3]; 3]>,
    /// Contact: closed and friction states, Hertz history, search anchors, outputs.
    pub contact: crate::contact::ContactState,
    pub balance: EnergyBalance,
    pub work: Work,
    pub clock: Clock,
    pub steps: Vec<StepRecord>,
    /// Natural frequencies (Hz) of the `*Frequency` steps, and the files they wrote.
    pub frequencies: Vec<f64>,
    pub mode_files: Vec<String>,
    /// Mass scaling in force (empty without it).
    #[serde(default)]
    pub mass_scaling: MassScalingState,
}

impl State {
    /// The state as bytes (a restart point): bincode keeps every f64 bit for bit, NaN
    /// included (a bolt without pretension holds NaN), which JSON cannot.
    pub fn to_bytes(&self) -> Vec<u8> {
        bincode::serialize(self).unwrap_or_default()
    }

    pub fn from_bytes(bytes: &[u8]) -> Result<State, String> {
        bincode::deserialize(bytes).map_err(|e| e.to_string())
    }
}

/// The mass scaling in force in a run.
#[derive(Clone, Debug, Default, Serialize, Deserialize)]
pub struct MassScalingState {
    /// Each model element's mass factor from the fixed definitions (empty: none).
    pub fixed: Vec<f64>,
    /// Each model element's total mass factor, fixed times variable (empty: none).
    pub factor: Vec<f64>,
    /// sqrt(factor): each element's stable increment factor (empty: none).
    pub dt_scale: Vec<f64>,
    /// Each node's mass with the scaling (empty: the engine's masses).
    pub node_mass: Vec<f64>,
    /// Increments of the current step after which the variable scaling is recomputed
    /// next (0: none is defined).
    pub next_variable: u64,
}

/// The nodal masses the run integrates with: the scaled ones when mass scaling is in
/// force (steps::mass_scaling), else `base` (the engine's).
#[inline]
pub fn node_masses<'a>(base: &'a [f64], state: &'a State) -> &'a [f64] {
    if state.mass_scaling.node_mass.is_empty() {
        base
    } else {
        &state.mass_scaling.node_mass
    }
}
