//! `*Dynamic, Explicit`: central differences with half-step velocities, as ABAQUS/Explicit.
//!
//! One increment from t_n to t_{n+1} = t_n + dt:
//! 1. [`accelerations`]: loads at t_n; a^n = M^-1 (f_ext^n - f_int^n - alpha M v^{n-1/2});
//!    v^{n+1/2} = v^{n-1/2} + (dt_prev + dt)/2 a^n (into the workspace); rigid bodies solve
//!    their own 6-dof equations; prescribed dofs take the velocity that meets their
//!    boundary condition and report the reaction; the state at t_n is complete: energies,
//!    history, frames (the caller's).
//! 2. [`advance`]: u^{n+1} = u^n + dt v^{n+1/2} (rigid bodies rotate exactly); the element
//!    pass gives f_int^{n+1}, the internal-energy increments and, when asked, the elements'
//!    stable increment on the deformed mesh.
//!
//! These functions read the immutable [`Engine`] and change only the [`State`] and the
//! scratch [`Workspace`]. Nothing allocates inside the loop.

use crate::element::rigid as rigid_kernel;
use crate::energy::{Energy, EnergyIncrement};
use crate::engine::block::PassInput;
use crate::engine::boundary::{Constraint, StepConstraints};
use crate::engine::loads::StepLoads;
use crate::engine::time_increment::StableIncrement;
use crate::engine::{Engine, Workspace, NODE_CHUNK, NODE_SPLIT};
use crate::error::RunError;
use crate::geom::cross;
use crate::model::{Amplitude, Model, Step};
use crate::state::State;
use rayon::prelude::*;
use std::time::Instant;

/// The prescribed-motion data of a step, split into deformable dofs and rigid-body
/// reference dofs.
pub struct StepMotion {
    pub constraints: StepConstraints,
    pub deformable: Vec<usize>,
    /// (body, constraint index) pairs.
    pub rigid: Vec<(usize, usize)>,
}

/// What a step applies: its loads, prescribed motion and ramped bolt pretensions.
pub struct StepSetup {
    pub loads: StepLoads,
    pub motion: StepMotion,
    /// (element, force, amplitude) of bolts whose pretension follows an amplitude.
    pub ramped_bolts: Vec<(usize, f64, Amplitude)>,
    /// `*Global Damping` alpha (1/s): added to every node's material alpha and applied to
    /// the rigid bodies' momentum.
    pub global_damping: f64,
}

impl StepSetup {
    /// The loads and constraints of `step`, with displacements at the step start taken
    /// from `state` (displacement boundaries ramp from there).
    pub fn new(
        model: &Model,
        engine: &Engine,
        state: &State,
        step: &Step,
        step_start_u: Option<&[[f64; 3]]>,
    ) -> Result<Result<StepSetup, RunError>, crate::error::Error> {
        let loads = StepLoads::build(model, step, &engine.element_nodal_mass)?;
        let motion = match motion(model, engine, state, step, step_start_u) {
            Ok(m) => m,
            Err(e) => return Ok(Err(e)),
        };
        let mut ramped_bolts = Vec::new();
        for bolt in &step.bolt_loads {
            let amp = bolt
                .amplitude
                .as_ref()
                .and_then(|a| model.amplitudes.get(a));
            let force = bolt.force.unwrap_or(f64::NAN);
            for &el in &bolt.elements {
                if let (Some(a), true) = (amp, force.is_finite()) {
                    ramped_bolts.push((el, force, a.clone()));
                }
            }
        }
        Ok(Ok(StepSetup {
            loads,
            motion,
            ramped_bolts,
            global_damping: step.global_damping,
        }))
    }
}

/// The prescribed motion of a step. The start values of displacement ramps are the
/// displacements at the step start (`step_start_u`; the current ones when None).
fn motion(
    model: &Model,
    engine: &Engine,
    state: &State,
    step: &Step,
    step_start_u: Option<&[[f64; 3]]>,
) -> Result<StepMotion, RunError> {
    let st = &state.nodal;
    let u = step_start_u.unwrap_or(&st.u);
    let constraints = StepConstraints::build(
        &model.boundaries,
        &step.boundaries,
        &model.amplitudes,
        step.explicit.time_period,
        |n, d| if d < 3 { u[n][d] } else { st.ur[n][d - 3] },
    );
    let mut deformable = Vec::new();
    let mut rigid = Vec::new();
    for (i, c) in constraints.list.iter().enumerate() {
        let n = c.node as usize;
        match engine.rigid_of_node[n] {
            Some(b) if engine.rigid[b as usize].ref_node == n => rigid.push((b as usize, i)),
            Some(_) => {
                return Err(RunError {
                    step: step.name.clone(),
                    time: state.clock.step_start + state.clock.t,
                    increment: state.clock.increments,
                    location: format!("node {}", engine.mesh.node_name(n)),
                    message: "a boundary condition on a node of a rigid body: constrain its reference node instead".into(),
                })
            }
            None => deformable.push(i),
        }
    }
    Ok(StepMotion {
        constraints,
        deformable,
        rigid,
    })
}

/// Start a step: bolt pretensions as the step sets them (a bolt with a force holds it, one
/// marked `fix` or not named keeps the length it has), and the nodes where external work
/// is done.
pub fn start_step(
    engine: &Engine,
    model: &Model,
    state: &mut State,
    step: &Step,
    setup: &StepSetup,
    first: bool,
) {
    // Reactions live only at the dofs this step prescribes; they are rewritten every
    // increment, so clearing them once per step is enough.
    let st = &mut state.nodal;
    st.rf.fill([0.0; 3]);
    st.rm.fill([0.0; 3]);
    // Loads are written only where a load vector has entries (see StepLoads::apply).
    st.f_ext.fill([0.0; 3]);
    st.m_ext.fill([0.0; 3]);
    release_bolts(engine, state);
    for bolt in &step.bolt_loads {
        let force = bolt.force.unwrap_or(f64::NAN);
        for &el in &bolt.elements {
            set_bolt_force(engine, state, el, force);
        }
    }
    let _ = model;
    let nodes = work_nodes(engine, setup);
    let w = &mut state.work;
    w.force = vec![[0.0; 3]; nodes.len()];
    w.moment = vec![[0.0; 3]; nodes.len()];
    w.nodes = nodes;
    // The previous step's last state already accounted the work up to now.
    w.at_step_start = !first;
}

/// Release every bolt pretension (a step starts without any; its `*Bolt Load`s then set
/// theirs): bolts keep the length they reached.
fn release_bolts(engine: &Engine, state: &mut State) {
    for (b, block) in engine.blocks.iter().enumerate() {
        for i in 0..block.len() {
            block.set_pretension(i, &mut state.blocks[b], f64::NAN);
        }
    }
}

/// Hold the axial force of bolt element `e` (model index) at `force` (N, tension positive;
/// NaN: release it, keeping its length). Elements that cannot be bolts are ignored (the
/// deck reader and `prepare` refuse them).
pub fn set_bolt_force(engine: &Engine, state: &mut State, e: usize, force: f64) {
    if let Some(s) = engine.slots[e] {
        let b = s.block as usize;
        engine.blocks[b].set_pretension(s.index as usize, &mut state.blocks[b], force);
    }
}

/// The nodes where external work can be done in a step: loaded or prescribed ones (for
/// the rest the applied force is zero and so is its work).
fn work_nodes(engine: &Engine, setup: &StepSetup) -> Vec<u32> {
    let mut nodes: Vec<u32> = setup
        .loads
        .vectors
        .iter()
        .flat_map(|v| v.force.iter().chain(&v.moment).map(|&(n, _)| n))
        .chain(setup.motion.constraints.list.iter().map(|c| c.node))
        .chain(engine.rigid.iter().map(|b| b.ref_node as u32))
        .collect();
    nodes.sort_unstable();
    nodes.dedup();
    nodes
}

/// The ramped bolt pretensions at step time `t` (total time `total`).
pub fn ramp_bolts(engine: &Engine, state: &mut State, setup: &StepSetup, t: f64, total: f64) {
    for (el, force, amp) in &setup.ramped_bolts {
        let a = crate::engine::amplitude::value(amp, t, total);
        set_bolt_force(engine, state, *el, force * a);
    }
}

/// Phase 1: accelerations and half-step velocities (into the workspace), reactions, and
/// the energies at t_n (returned, not yet committed). `t` is the step time, `t0` the total
/// time at the step start.
#[allow(clippy::too_many_arguments)]
pub fn accelerations(
    engine: &Engine,
    state: &mut State,
    ws: &mut Workspace,
    setup: &StepSetup,
    t: f64,
    t0: f64,
    dt: f64,
) -> Energy {
    let dt_prev = state.clock.dt_prev;
    let dt_avg = 0.5 * (dt_prev + dt);
    let st = &mut state.nodal;
    setup.loads.apply(t, t0 + t, &mut st.f_ext, &mut st.m_ext);
    engine.ties.transfer_force(&st.f_ext, &mut st.f_int);
    if !engine.equations.is_empty() {
        let mass = if state.mass_scaling.node_mass.is_empty() {
            &engine.mass
        } else {
            &state.mass_scaling.node_mass
        };
        let (inertia, alpha, global) =
            (&engine.inertia, &engine.damping_alpha, setup.global_damping);
        let (v, vr) = (&st.v, &st.vr);
        engine.equations.transfer_force(
            &st.f_ext,
            &mut st.f_int,
            &st.m_ext,
            &mut st.m_int,
            |n, d| {
                let m = crate::engine::equation::EquationSet::own_mass(mass, inertia, n, d);
                let vel = if d < 3 { v[n][d] } else { vr[n][d - 3] };
                (alpha[n] + global) * m * vel
            },
        );
    }
    {
        let rot = engine.has_rotations;
        let mass = if state.mass_scaling.node_mass.is_empty() {
            &engine.mass
        } else {
            &state.mass_scaling.node_mass
        };
        let (inertia, alpha) = (&engine.inertia, &engine.damping_alpha);
        let global = setup.global_damping;
        let (f_ext, f_int, m_ext, m_int, v, vr) =
            (&st.f_ext, &st.f_int, &st.m_ext, &st.m_int, &st.v, &st.vr);
        (
            ws.v_next.par_chunks_mut(NODE_SPLIT),
            ws.vr_next.par_chunks_mut(NODE_SPLIT),
            st.a.par_chunks_mut(NODE_SPLIT),
            st.ar.par_chunks_mut(NODE_SPLIT),
        )
            .into_par_iter()
            .enumerate()
            .for_each(|(c, (vn, vrn, a, ar))| {
                // The chunk's slice of every input, cut to the chunk's length: the loops
                // below then index within known bounds (no bounds checks in the hot loop).
                let r = c * NODE_SPLIT..c * NODE_SPLIT + vn.len();
                let n = vn.len();
                let (mass, alpha) = (&mass[r.clone()][..n], &alpha[r.clone()][..n]);
                let (f_ext, f_int, v) = (&f_ext[r.clone()], &f_int[r.clone()], &v[r.clone()]);
                let (f_ext, f_int, v, a) = (&f_ext[..n], &f_int[..n], &v[..n], &mut a[..n]);
                for k in 0..n {
                    let m = mass[k];
                    // Massless translations belong to rigid bodies or fixed nodes: they
                    // are set below.
                    let inv_m = if m > 0.0 { 1.0 / m } else { 0.0 };
                    let damping = (alpha[k] + global) * m;
                    for d in 0..3 {
                        a[k][d] = (f_ext[k][d] - f_int[k][d] - damping * v[k][d]) * inv_m;
                        vn[k][d] = v[k][d] + dt_avg * a[k][d];
                    }
                }
                if rot {
                    let (m_ext, m_int, vr) = (&m_ext[r.clone()], &m_int[r.clone()], &vr[r]);
                    let (m_ext, m_int, vr) = (&m_ext[..n], &m_int[..n], &vr[..n]);
                    let (inertia, ar, vrn) =
                        (&inertia[c * NODE_SPLIT..][..n], &mut ar[..n], &mut vrn[..n]);
                    for k in 0..n {
                        let alpha_n = alpha[k] + global;
                        for d in 0..3 {
                            let j = inertia[k][d];
                            ar[k][d] = if j > 0.0 {
                                (m_ext[k][d] - m_int[k][d] - alpha_n * j * vr[k][d]) / j
                            } else {
                                0.0
                            };
                            vrn[k][d] = vr[k][d] + dt_avg * ar[k][d];
                        }
                    }
                }
            });
    }
    let global = setup.global_damping;
    if !engine.equations.is_empty() {
        equation_masters(engine, state, ws, global, dt_avg);
    }
    let rigid = rigid_accelerations(
        engine,
        state,
        ws,
        &setup.motion,
        global,
        [t, t0, dt, dt_avg],
    );
    prescribe(
        engine,
        state,
        ws,
        &setup.motion,
        global,
        [t, t0, dt, dt_avg],
    );
    engine.ties.interpolate(&mut ws.v_next, &mut state.nodal.a);
    if !engine.equations.is_empty() {
        let st = &mut state.nodal;
        engine
            .equations
            .interpolate(&mut ws.v_next, &mut st.a, &mut ws.vr_next, &mut st.ar);
    }
    nodal_energies(engine, state, ws, global, dt_avg, rigid)
}

/// The independent dofs of `*Equation`s: integrated with their own mass and their
/// dependents' shares (the force shares are already in f_int, `EquationSet::transfer_force`).
fn equation_masters(
    engine: &Engine,
    state: &mut State,
    ws: &mut Workspace,
    global_damping: f64,
    dt_avg: f64,
) {
    let eqs = &engine.equations;
    let mass = if state.mass_scaling.node_mass.is_empty() {
        &engine.mass
    } else {
        &state.mass_scaling.node_mass
    };
    let st = &mut state.nodal;
    for (m, &(n, d)) in eqs.masters.iter().enumerate() {
        let (n, d) = (n as usize, d as usize);
        let total = eqs.master_mass(m, mass, &engine.inertia);
        let own = crate::engine::equation::EquationSet::own_mass(mass, &engine.inertia, n, d);
        let alpha = engine.damping_alpha[n] + global_damping;
        let (f, vel) = if d < 3 {
            (st.f_ext[n][d] - st.f_int[n][d], st.v[n][d])
        } else {
            (st.m_ext[n][d - 3] - st.m_int[n][d - 3], st.vr[n][d - 3])
        };
        let acc = if total > 0.0 {
            (f - alpha * own * vel) / total
        } else {
            0.0
        };
        if d < 3 {
            st.a[n][d] = acc;
            ws.v_next[n][d] = vel + dt_avg * acc;
        } else {
            st.ar[n][d - 3] = acc;
            ws.vr_next[n][d - 3] = vel + dt_avg * acc;
        }
    }
}

#[allow(clippy::too_many_arguments)]
fn rigid_accelerations(
    engine: &Engine,
    state: &mut State,
    ws: &mut Workspace,
    motion: &StepMotion,
    global_damping: f64,
    [t, t0, dt, dt_avg]: [f64; 4],
) -> RigidEnergy {
    let mut energy = RigidEnergy::default();
    for (bi, body) in engine.rigid.iter().enumerate() {
        let rotation = state.rigid_rotation[bi];
        let r = body.ref_node;
        let st = &state.nodal;
        let x_ref: [f64; 3] = std::array::from_fn(|k| engine.x0[r][k] + st.u[r][k]);
        let (mut force, mut moment) = crate::engine::rigid::resultant(
            body, x_ref, &engine.x0, &st.u, &st.f_ext, &st.f_int, &st.m_ext, &st.m_int,
        );
        // Global damping: -alpha times the body's momentum (the 6x6 mass matrix about the
        // reference node times the generalised velocity), as for a node -alpha m v.
        let damping = if global_damping > 0.0 {
            let (p, l) = rigid_kernel::momentum(&body.props, &rotation, st.v[r], st.vr[r]);
            let fd: [f64; 3] = std::array::from_fn(|k| -global_damping * p[k]);
            let md: [f64; 3] = std::array::from_fn(|k| -global_damping * l[k]);
            for k in 0..3 {
                force[k] += fd[k];
                moment[k] += md[k];
            }
            Some((fd, md))
        } else {
            None
        };
        let mut prescribed = [None; 6];
        for &(b, ci) in &motion.rigid {
            if b == bi {
                let c = &motion.constraints.list[ci];
                let d = c.dof as usize;
                let (v_old, u_now) = if d < 3 {
                    (st.v[r][d], st.u[r][d])
                } else {
                    (st.vr[r][d - 3], st.ur[r][d - 3])
                };
                let target = if dt > 0.0 {
                    motion.constraints.half_step_velocity(c, t, dt, t0, u_now)
                } else {
                    v_old
                };
                prescribed[d] = Some(if dt_avg > 0.0 {
                    (target - v_old) / dt_avg
                } else {
                    0.0
                });
            }
        }
        let w_old = st.vr[r];
        let (acc, reaction) = body.accelerations(&rotation, prescribed, w_old, force, moment);
        let v_ref: [f64; 3] = std::array::from_fn(|k| st.v[r][k] + dt_avg * acc[k]);
        let w: [f64; 3] = std::array::from_fn(|k| w_old[k] + dt_avg * acc[3 + k]);
        let st = &mut state.nodal;
        st.a[r] = [acc[0], acc[1], acc[2]];
        st.ar[r] = [acc[3], acc[4], acc[5]];
        st.rf[r] = [reaction[0], reaction[1], reaction[2]];
        st.rm[r] = [reaction[3], reaction[4], reaction[5]];
        ws.v_next[r] = v_ref;
        ws.vr_next[r] = w;
        let v_mid: [f64; 3] = std::array::from_fn(|k| 0.5 * (st.v[r][k] + v_ref[k]));
        let w_mid: [f64; 3] = std::array::from_fn(|k| 0.5 * (w_old[k] + w[k]));
        energy.kinetic += rigid_kernel::kinetic_energy(&body.props, &rotation, v_mid, w_mid);
        if let Some((fd, md)) = damping {
            // Work of the damping force (at v^{n-1/2}) over the interval, at the velocity
            // of t_n, as the nodes count it.
            for k in 0..3 {
                energy.damping -= (fd[k] * v_mid[k] + md[k] * w_mid[k]) * dt_avg;
            }
        }
        for (i, &n) in body.nodes.iter().enumerate() {
            let off = body.offset(&rotation, i);
            let c = cross(w, off);
            ws.v_next[n as usize] = std::array::from_fn(|k| v_ref[k] + c[k]);
            ws.vr_next[n as usize] = w;
        }
    }
    energy
}

/// The rigid bodies' kinetic energy at t_n and their global-damping work of the interval.
#[derive(Default)]
struct RigidEnergy {
    kinetic: f64,
    damping: f64,
}

/// Prescribed dofs of deformable nodes: the velocity that meets the boundary condition,
/// and the reaction it needs.
#[allow(clippy::too_many_arguments)]
fn prescribe(
    engine: &Engine,
    state: &mut State,
    ws: &mut Workspace,
    motion: &StepMotion,
    global_damping: f64,
    [t, t0, dt, dt_avg]: [f64; 4],
) {
    let e = engine;
    let mass = if state.mass_scaling.node_mass.is_empty() {
        &e.mass
    } else {
        &state.mass_scaling.node_mass
    };
    let st = &mut state.nodal;
    for &ci in &motion.deformable {
        let c: &Constraint = &motion.constraints.list[ci];
        let n = c.node as usize;
        let d = c.dof as usize;
        let (rot, k) = (d >= 3, d % 3);
        let alpha = e.damping_alpha[n] + global_damping;
        // An equation's independent dof carries its dependents' inertia too.
        let m_eq = e
            .equations
            .master(n, d)
            .map(|m| e.equations.master_mass(m, mass, &e.inertia));
        let (v_old, u_now, m, f) = if rot {
            (
                st.vr[n][k],
                st.ur[n][k],
                e.inertia[n][k],
                st.m_ext[n][k] - st.m_int[n][k] - alpha * e.inertia[n][k] * st.vr[n][k],
            )
        } else {
            let m = mass[n];
            (
                st.v[n][k],
                st.u[n][k],
                m,
                st.f_ext[n][k] - st.f_int[n][k] - alpha * m * st.v[n][k],
            )
        };
        let target = if dt > 0.0 {
            motion.constraints.half_step_velocity(c, t, dt, t0, u_now)
        } else {
            v_old
        };
        let acc = if dt_avg > 0.0 {
            (target - v_old) / dt_avg
        } else {
            0.0
        };
        let reaction = m_eq.unwrap_or(m) * acc - f;
        if rot {
            ws.vr_next[n][k] = target;
            st.ar[n][k] = acc;
            st.rm[n][k] = reaction;
        } else {
            ws.v_next[n][k] = target;
            st.a[n][k] = acc;
            st.rf[n][k] = reaction;
        }
    }
}

/// Kinetic energy at t_n, and the external and damping work of the interval that ends at
/// t_n, added to the committed energies.
fn nodal_energies(
    engine: &Engine,
    state: &mut State,
    ws: &mut Workspace,
    global_damping: f64,
    dt_avg: f64,
    rigid: RigidEnergy,
) -> Energy {
    let e = engine;
    let dt_prev = state.clock.dt_prev;
    let st = &state.nodal;
    let rot = e.has_rotations;
    let damped = e.has_damping || global_damping > 0.0;
    let work = &mut state.work;
    // Damping work over [t_{n-1/2}, t_{n+1/2}]; at a step start the first half was counted
    // by the previous step's last state.
    let dt_damp = if work.at_step_start {
        dt_avg - 0.5 * dt_prev
    } else {
        dt_avg
    };
    let mass = if state.mass_scaling.node_mass.is_empty() {
        &e.mass
    } else {
        &state.mass_scaling.node_mass
    };
    let (inertia, alpha) = (&e.inertia, &e.damping_alpha);
    let (v, vr, a, ar) = (&st.v, &st.vr, &st.a, &st.ar);
    // The velocity at t_n: v^{n-1/2} + dt_prev/2 a^n (exact also at the first and the last
    // state of a step, where the increments around t_n differ).
    let half = 0.5 * dt_prev;
    ws.node_sums
        .par_iter_mut()
        .enumerate()
        .for_each(|(c, sum)| {
            let (mut ke, mut vd) = (0.0, 0.0);
            // The chunk's slices, cut to its length (no bounds checks in the loops).
            let r = c * NODE_CHUNK..((c + 1) * NODE_CHUNK).min(mass.len());
            let n = r.len();
            let (mass, alpha) = (&mass[r.clone()][..n], &alpha[r.clone()][..n]);
            let (v, a) = (&v[r.clone()][..n], &a[r.clone()][..n]);
            for k in 0..n {
                let m = mass[k];
                for d in 0..3 {
                    let vm = v[k][d] + half * a[k][d];
                    ke += 0.5 * m * vm * vm;
                    if damped {
                        vd += (alpha[k] + global_damping) * m * v[k][d] * vm * dt_damp;
                    }
                }
                if rot {
                    let (j, vr, ar) = (inertia[r.start + k], vr[r.start + k], ar[r.start + k]);
                    for d in 0..3 {
                        let wm = vr[d] + half * ar[d];
                        ke += 0.5 * j[d] * wm * wm;
                        if damped {
                            vd += (alpha[k] + global_damping) * j[d] * vr[d] * wm * dt_damp;
                        }
                    }
                }
            }
            *sum = [ke, 0.0, vd];
        });
    let mut total = [0.0; 3];
    for c in &ws.node_sums {
        for k in 0..3 {
            total[k] += c[k];
        }
    }
    // External work, trapezoidal over the last displacement increment, on the nodes where
    // a load or a reaction acts (in node order, so the sum is reproducible). The applied
    // forces now replace the last state's in `work` (the trapezoid's start of the next
    // interval); `commit` accepts the whole state.
    let mut wk = 0.0;
    for (i, &n) in work.nodes.iter().enumerate() {
        let n = n as usize;
        let f_now: [f64; 3] = std::array::from_fn(|d| st.f_ext[n][d] + st.rf[n][d]);
        let m_now: [f64; 3] = std::array::from_fn(|d| st.m_ext[n][d] + st.rm[n][d]);
        if !work.at_step_start {
            for d in 0..3 {
                wk += 0.5 * (work.force[i][d] + f_now[d]) * st.du[n][d]
                    + 0.5 * (work.moment[i][d] + m_now[d]) * st.dur[n][d];
            }
        }
        work.force[i] = f_now;
        work.moment[i] = m_now;
    }
    work.at_step_start = false;
    // Rigid-body nodes carry no mass of their own: their bodies' energy is added here.
    let committed = state.balance.energy;
    Energy {
        allke: total[0] + rigid.kinetic,
        allwk: committed.allwk + wk,
        allvd: committed.allvd + total[2] + rigid.damping,
        ..committed
    }
}

/// Velocities at t_n, v^{n-1/2} + dt_prev/2 a^n, only when output is written.
pub fn output_velocities(state: &mut State) {
    let half = 0.5 * state.clock.dt_prev;
    let st = &mut state.nodal;
    for n in 0..st.v.len() {
        for d in 0..3 {
            st.v_out[n][d] = st.v[n][d] + half * st.a[n][d];
            st.vr_out[n][d] = st.vr[n][d] + half * st.ar[n][d];
        }
    }
}

/// Phase 2: positions at t_{n+1}, then internal forces and internal energy (added to the
/// committed energies). With `refresh`, the continuum elements' stable increment on the
/// deformed mesh comes back from the same pass.
pub fn advance(
    engine: &Engine,
    state: &mut State,
    ws: &mut Workspace,
    dt: f64,
    bulk: (f64, f64),
    refresh: bool,
) -> StableIncrement {
    std::mem::swap(&mut state.nodal.v, &mut ws.v_next);
    std::mem::swap(&mut state.nodal.vr, &mut ws.vr_next);
    {
        let st = &mut state.nodal;
        let rot = engine.has_rotations;
        let (v, vr) = (&st.v, &st.vr);
        (
            st.u.par_chunks_mut(NODE_SPLIT),
            st.du.par_chunks_mut(NODE_SPLIT),
            st.ur.par_chunks_mut(NODE_SPLIT),
            st.dur.par_chunks_mut(NODE_SPLIT),
        )
            .into_par_iter()
            .enumerate()
            .for_each(|(c, (u, du, ur, dur))| {
                // Slices of the chunk's length: no bounds checks in the loops.
                let n = u.len();
                let (v, du) = (&v[c * NODE_SPLIT..][..n], &mut du[..n]);
                for k in 0..n {
                    for d in 0..3 {
                        du[k][d] = dt * v[k][d];
                        u[k][d] += du[k][d];
                    }
                }
                if rot {
                    let (vr, ur, dur) = (&vr[c * NODE_SPLIT..][..n], &mut ur[..n], &mut dur[..n]);
                    for k in 0..n {
                        for d in 0..3 {
                            dur[k][d] = dt * vr[k][d];
                            ur[k][d] += dur[k][d];
                        }
                    }
                }
            });
    }
    move_rigid_bodies(engine, state, dt);
    let (inc, dt_elements) = internal_forces(engine, state, ws, dt, bulk, refresh);
    let e = &mut state.balance.energy;
    e.allse += inc.strain;
    e.allpd += inc.plastic;
    e.allae += inc.hourglass;
    e.allvd += inc.viscous;
    e.allfd += inc.friction;
    e.allwk += inc.work;
    dt_elements
}

/// Rigid bodies: the reference node moved with the others; rotate exactly and place the
/// body's nodes (their increments are what the element loop sees).
fn move_rigid_bodies(engine: &Engine, state: &mut State, dt: f64) {
    let st = &mut state.nodal;
    for (b, body) in engine.rigid.iter().enumerate() {
        let r = body.ref_node;
        let w = st.vr[r];
        let rotation = rigid_kernel::rotate(&state.rigid_rotation[b], w, dt);
        state.rigid_rotation[b] = rotation;
        let x_ref: [f64; 3] = std::array::from_fn(|k| engine.x0[r][k] + st.u[r][k]);
        let v_ref = st.v[r];
        for (i, &n) in body.nodes.iter().enumerate() {
            let n = n as usize;
            let off = body.offset(&rotation, i);
            for k in 0..3 {
                // The nodal loop already advanced u by dt v: the increment the elements see
                // is measured from the position before it.
                let u_new = x_ref[k] + off[k] - engine.x0[n][k];
                st.du[n][k] = u_new - (st.u[n][k] - st.du[n][k]);
                st.u[n][k] = u_new;
                st.dur[n][k] = dt * w[k];
                st.ur[n][k] = st.ur[r][k];
            }
            let c = cross(w, off);
            st.v[n] = std::array::from_fn(|k| v_ref[k] + c[k]);
            st.vr[n] = w;
        }
    }
}

/// The element pass over every block, then the ordered gather of the slabs into nodal
/// forces, then contact.
fn internal_forces(
    engine: &Engine,
    state: &mut State,
    ws: &mut Workspace,
    dt: f64,
    bulk: (f64, f64),
    refresh: bool,
) -> (EnergyIncrement, StableIncrement) {
    let st = &state.nodal;
    let input = PassInput {
        du: &st.du,
        dur: &st.dur,
        u: &st.u,
        ur: &st.ur,
        v: &st.v,
        x0: &engine.x0,
        dt,
        bulk_viscosity: bulk,
        laws: &engine.laws,
        materials: &engine.materials,
        stable_increment: refresh,
        dt_scale: &state.mass_scaling.dt_scale,
    };
    let mut total = EnergyIncrement::default();
    let mut dt_elements = StableIncrement::NONE;
    let mut slab: &mut [[f64; 3]] = &mut ws.slab;
    let mut mslab: &mut [[f64; 3]] = &mut ws.mslab;
    for (b, block) in engine.blocks.iter().enumerate() {
        let (f, rest) = std::mem::take(&mut slab).split_at_mut(block.force_slots());
        slab = rest;
        let (m, rest) = std::mem::take(&mut mslab).split_at_mut(block.moment_slots());
        mslab = rest;
        let r = block.internal_force(&input, &mut state.blocks[b], f, m, &mut ws.chunks[b]);
        total += r.energy;
        dt_elements = dt_elements.min(r.dt);
    }
    let st = &mut state.nodal;
    gather(&ws.slab, &engine.gather, &mut st.f_int);
    gather(&ws.mslab, &engine.mgather, &mut st.m_int);
    if !engine.contact.is_empty() {
        let started = Instant::now();
        let c = crate::contact::coupling::add_forces(
            &engine.contact,
            &mut state.contact,
            &mut ws.contact,
            &engine.x0,
            &st.u,
            &st.du,
            &mut st.f_int,
            &mut st.m_int,
        );
        ws.contact_seconds += started.elapsed().as_secs_f64();
        // The penalty springs store energy (a state: exact when a point enters or leaves
        // contact within an increment, where a trapezoid of the forces is not); friction
        // dissipates.
        total.strain += c.elastic_change;
        total.friction += c.friction_dissipation;
    }
    (total, dt_elements)
}

fn gather(slab: &[[f64; 3]], map: &crate::engine::GatherMap, out: &mut [[f64; 3]]) {
    out.par_chunks_mut(NODE_SPLIT)
        .enumerate()
        .for_each(|(c, chunk)| {
            // The chunk's node pointers (one more than its nodes: each node's slots end
            // where the next one's start).
            let ptr = &map.ptr[c * NODE_SPLIT..][..chunk.len() + 1];
            for (f, w) in chunk.iter_mut().zip(ptr.windows(2)) {
                let mut sum = [0.0; 3];
                for &s in &map.slots[w[0] as usize..w[1] as usize] {
                    let x = slab[s as usize];
                    sum[0] += x[0];
                    sum[1] += x[1];
                    sum[2] += x[2];
                }
                *f = sum;
            }
        });
}
