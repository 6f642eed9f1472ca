//! What contact carries from one increment to the next, and so what a restart must restore:
//! per slave point the `closed` flag (`no separation`), the tangential (friction) force and
//! the facet it projected on (tracked while the point still projects on it); per pair the
//! Hertz history (the penetration at the last two evaluations and the tangent stiffness, for
//! the stable increment) and the CFN/CFS/CPRESS output of the last evaluation; the nodal
//! contributions of the last evaluation (CFORCE), the stored energy (the next evaluation's
//! strain-energy increment is measured from it), and where the pair's search grid was last
//! built and how often (the grid follows from them, see `search`).
//!
//! Plain data, `Serialize`/`Deserialize`; sized by [`ContactState::new`] from the pair
//! configuration it belongs to. Not in it: the search grids (`search::ContactCache`).

use super::pair::{ContactKernel, ContactSet};
use super::rail_surface::MAX_PATCH;
use serde::{Deserialize, Serialize};

/// History output of one pair at the last evaluation.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct PairOutput {
    pub cfn: f64,
    pub cfs: f64,
    pub cpress: f64,
    /// ABAQUS COPEN: the opening of the pair's most closed point (negative: the
    /// penetration, for HERTZ the approach delta; 0 while no gap is defined: no master
    /// facet under any slave point, the wheel off the rail).
    #[serde(default)]
    pub copen: f64,
}

/// The evolving state of one slave point.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct PointState {
    /// Has penetrated at some evaluation (never reset: under `no separation` the point then
    /// carries tension whenever it has a facet).
    pub(super) closed: bool,
    /// Tangential force on the slave (the friction state, `friction::coulomb_update`).
    pub(super) friction: [f64; 3],
    /// The master facet of the last evaluation's hit (None: no facet, or a wheel master).
    pub(super) facet: Option<usize>,
}

/// The evolving state of one pair.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct PairState {
    pub(super) points: Vec<PointState>,
    /// Current Hertz tangent stiffness (for the stable increment).
    pub(super) k_hertz: f64,
    /// Penetration of the most closed point (negative: the smallest open gap) at the last
    /// and the previous evaluation, to foresee how stiff a Hertz contact is about to get;
    /// None while no point found the master.
    pub(super) delta: Option<f64>,
    pub(super) delta_prev: Option<f64>,
    pub(super) out: PairOutput,
    /// Displacements of the master nodes (`Pair::master_nodes` order) when the search grid
    /// was last built: the next build is due when they have moved half the capture distance
    /// (`search::needs_rebuild`), and the grid itself is rebuilt from them in a new cache.
    pub(super) grid_anchor: Vec<[f64; 3]>,
    /// Number of search-grid builds so far (0: none yet).
    pub(super) grid_builds: usize,
    /// A 3D wheel-rail pair: the rail nodes and weights of the last contact point (the rail
    /// side's effective mass in the stable increment); None before the first contact.
    #[serde(default)]
    pub(super) rail_support: Option<RailSupport>,
}

/// The rail nodes carrying a 3D wheel-rail contact point and their weights
/// (`rail_surface::PatchSupport`), refilled in place (no allocation once grown).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct RailSupport {
    pub(super) nodes: Vec<usize>,
    pub(super) weights: Vec<f64>,
}

/// A force and moment contact put on a node at the last evaluation (the opposite of what
/// went into the internal forces).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct NodalContribution {
    pub(super) node: usize,
    pub(super) force: [f64; 3],
    pub(super) moment: [f64; 3],
}

/// The contact state of a run.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct ContactState {
    pub(super) pairs: Vec<PairState>,
    /// Nodal forces and moments of the last evaluation, pairs in order (CFORCE).
    pub(super) contributions: Vec<NodalContribution>,
    /// Stored penalty energy of all pairs at the last evaluation.
    pub(super) elastic: f64,
}

impl ContactState {
    /// The state before the first increment: every point open, no friction, no history.
    pub fn new(set: &ContactSet) -> ContactState {
        let pairs = set
            .pairs
            .iter()
            .map(|p| PairState {
                points: vec![PointState::default(); p.points.len()],
                ..PairState::default()
            })
            .collect();
        ContactState {
            pairs,
            contributions: Vec::with_capacity(contribution_capacity(set)),
            elastic: 0.0,
        }
    }
}

/// Room for the nodal contributions of one evaluation (a slave point and up to four facet
/// nodes each; 8 more per pair for the wheel and the fibre couples; a 3D wheel its rail
/// support and the wheel's force and moment) so that the steady state does not allocate.
pub(super) fn contribution_capacity(set: &ContactSet) -> usize {
    set.pairs
        .iter()
        .map(|p| match p.kernel {
            ContactKernel::WheelRail3d(_) => MAX_PATCH + 2,
            _ => 5 * p.points.len() + 8,
        })
        .sum()
}

/// `delta` as stored: None for "no point found the master" (-inf in the arithmetic).
#[inline]
pub(super) fn stored_delta(d: f64) -> Option<f64> {
    (d != f64::NEG_INFINITY).then_some(d)
}

/// `delta` for the arithmetic (see [`stored_delta`]).
#[inline]
pub(super) fn delta_value(d: Option<f64>) -> f64 {
    d.unwrap_or(f64::NEG_INFINITY)
}
