//! The stable time increment, element by element, as ABAQUS/Explicit estimates it:
//! continuum elements L_e / c_d reduced by the damping the bulk viscosity adds, beams
//! 2 / omega_max of the element with its lumped mass, springs and dashpots from the
//! masses of their nodes. The smallest, times a safety factor, is the increment.
//!
//! Each family computes its own limit (`ElementBlock::stable_increment`); continuum
//! families also return it from the element pass on the deformed mesh when the step asks.
//! This module holds the result type and the node masses connectors see.

use super::block::DtContext;
use super::Engine;
use crate::element::rigid;
use crate::geom::cross;
use crate::state::node_masses;
use crate::state::State;

/// The controlling element of the stable increment.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StableIncrement {
    /// Stable increment of the controlling element, before the safety factor.
    pub dt: f64,
    /// Model index of the controlling element, if any element limits it.
    pub element: Option<usize>,
}

impl StableIncrement {
    pub const NONE: StableIncrement = StableIncrement {
        dt: f64::INFINITY,
        element: None,
    };

    pub fn min(self, other: StableIncrement) -> StableIncrement {
        // Ties go to the lower element index so the answer does not depend on threads.
        if other.dt < self.dt || (other.dt == self.dt && other.element < self.element) {
            other
        } else {
            self
        }
    }
}

/// Effective mass of a node for a connector acting along the unit direction `n`: the
/// node's lumped mass, infinite for massless (necessarily fixed) nodes, and for a node of
/// a rigid body the mass the body presents at that point along n, 1 / (n . a_P) with a_P
/// the point's acceleration under a unit force n there (translation and rotation of the
/// body both give way).
pub fn node_mass(engine: &Engine, state: &State, node: usize, n: [f64; 3]) -> f64 {
    if let Some(b) = engine.rigid_of_node[node] {
        let body = &engine.rigid[b as usize];
        let r: [f64; 3] = std::array::from_fn(|k| {
            engine.x0[node][k] + state.nodal.u[node][k]
                - engine.x0[body.ref_node][k]
                - state.nodal.u[body.ref_node][k]
        });
        let moment = cross(r, n);
        let mut held = [None; 6];
        if body.planar {
            for k in [2, 3, 4] {
                held[k] = Some(0.0);
            }
        }
        let (acc, _) = rigid::accelerations(
            &body.props,
            &state.rigid_rotation[b as usize],
            [0.0; 3],
            n,
            moment,
            &held,
        );
        let alpha = [acc[3], acc[4], acc[5]];
        let ar = cross(alpha, r);
        let along: f64 = (0..3).map(|k| n[k] * (acc[k] + ar[k])).sum();
        return if along > 0.0 {
            1.0 / along
        } else {
            f64::INFINITY
        };
    }
    let masses = node_masses(&engine.mass, state);
    let eqs = &engine.equations;
    if !eqs.is_empty()
        && (0..3).any(|d| eqs.master(node, d).is_some() || eqs.dependent_index(node, d).is_some())
    {
        // Dof by dof: an equation's dofs move with their dependents or masters.
        let inv: f64 = (0..3)
            .map(|d| {
                let m = eqs.effective_mass(node, d, masses, &engine.inertia);
                if m > 0.0 {
                    n[d] * n[d] / m
                } else {
                    0.0
                }
            })
            .sum();
        return if inv > 0.0 { 1.0 / inv } else { f64::INFINITY };
    }
    let m = masses[node];
    if m > 0.0 {
        m
    } else {
        f64::INFINITY
    }
}

/// The lumped mass of a node: its body's mass for rigid-body nodes, infinite for massless
/// (necessarily fixed) nodes; mass scaling included.
pub fn lumped_node_mass(engine: &Engine, state: &State, node: usize) -> f64 {
    if let Some(b) = engine.rigid_of_node[node] {
        // A massless body moves as prescribed: nothing it touches can move it.
        let m = engine.rigid[b as usize].props.mass;
        return if m > 0.0 { m } else { f64::INFINITY };
    }
    let m = node_masses(&engine.mass, state)[node];
    if m > 0.0 {
        m
    } else {
        f64::INFINITY
    }
}

/// The central-difference limit with mass-proportional damping alpha (1/s): for the
/// highest mode omega = 2 / dt of the undamped limit dt, zeta = alpha / (2 omega) and the
/// limit is (2 / omega)(sqrt(1 + zeta^2) - zeta) (ABAQUS Analysis User's Guide, "Explicit
/// dynamic analysis", the stability limit with damping). The same dt without damping.
pub fn damped(dt: f64, alpha: f64) -> f64 {
    if alpha <= 0.0 || !dt.is_finite() {
        return dt;
    }
    let zeta = 0.25 * alpha * dt;
    // sqrt(1 + z^2) - z written without cancellation.
    dt / ((1.0 + zeta * zeta).sqrt() + zeta)
}

/// The largest mass-proportional damping of any node in a step with `*Global Damping`
/// alpha `global`: the damping the increment must allow for (conservative: the fastest
/// element and the most damped node are taken to meet).
pub fn damping_alpha(engine: &Engine, global: f64) -> f64 {
    engine.damping_alpha.iter().fold(0.0f64, |a, &b| a.max(b)) + global.max(0.0)
}

/// The smallest stable increment of the blocks now, with the step's damping
/// (`global_damping`, the `*Global Damping` alpha, plus the materials'): all of them
/// (`all`), or only those whose limit does not follow the deforming mesh (`!all`: beams,
/// connectors).
pub fn elements(
    engine: &Engine,
    state: &State,
    bulk: (f64, f64),
    all: bool,
    global_damping: f64,
) -> StableIncrement {
    let s = undamped(engine, state, bulk, all);
    StableIncrement {
        dt: damped(s.dt, damping_alpha(engine, global_damping)),
        ..s
    }
}

fn undamped(engine: &Engine, state: &State, bulk: (f64, f64), all: bool) -> StableIncrement {
    let node_mass = |n: usize, dir: [f64; 3]| node_mass(engine, state, n, dir);
    let ctx = DtContext {
        x0: &engine.x0,
        u: &state.nodal.u,
        bulk_viscosity: bulk,
        materials: &engine.materials,
        node_mass: &node_mass,
        dt_scale: &state.mass_scaling.dt_scale,
    };
    engine
        .blocks
        .iter()
        .enumerate()
        .filter(|(_, b)| all || !b.deforms_increment())
        .map(|(i, b)| b.stable_increment(&state.blocks[i], &ctx))
        .fold(StableIncrement::NONE, StableIncrement::min)
}

/// The `count` elements with the smallest stable increments now, smallest first (ties in
/// element order): where a user looks to raise the increment.
pub fn smallest(
    engine: &Engine,
    state: &State,
    bulk: (f64, f64),
    count: usize,
) -> Vec<(usize, f64)> {
    let node_mass = |n: usize, dir: [f64; 3]| node_mass(engine, state, n, dir);
    let ctx = DtContext {
        x0: &engine.x0,
        u: &state.nodal.u,
        bulk_viscosity: bulk,
        materials: &engine.materials,
        node_mass: &node_mass,
        dt_scale: &state.mass_scaling.dt_scale,
    };
    let mut all = Vec::new();
    for (i, b) in engine.blocks.iter().enumerate() {
        b.element_increments(&state.blocks[i], &ctx, &mut all);
    }
    all.retain(|(_, dt)| dt.is_finite());
    all.sort_by(|a, b| a.1.total_cmp(&b.1).then(a.0.cmp(&b.0)));
    all.truncate(count);
    all
}
