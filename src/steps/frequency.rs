//! `*Frequency`: natural frequencies and mass-normalised mode shapes about the reference
//! configuration, K phi = omega^2 M phi, undamped.
//!
//! Method, for the next engineer:
//! - **Dofs.** Translations (2 in planar models, 3 in 3D) at every node, rotations (dof 6 in
//!   planar models, 4-6 in 3D) at beam nodes, nodes with rotary inertia and rigid-body
//!   reference nodes. Zero-valued `*Boundary` dofs (model and step level) are removed; a
//!   non-zero prescribed value is an error (a frequency step is about the reference state).
//!   Dofs with neither mass nor stiffness are dropped.
//! - **Constraints by transformation u = T q.** Rigid bodies, kinematic couplings and MPCs
//!   (all rigid bodies of the engine): a member node moves as u = u_ref + theta_ref x r,
//!   theta = theta_ref. Ties: a slave translation is the master facet's interpolation
//!   sum w_i u_i (the engine's `TieSet`; rotations of tied beam nodes stay free). Element
//!   stiffness is assembled directly as T^T K T. The mass is the engine's lumping (ties
//!   already handed slave mass to the masters), the rigid bodies' 6x6 (planar 3x3) mass
//!   matrices about their reference nodes; so M is diagonal except for those small blocks.
//! - **Contact.** Pairs with `no separation` (HARD or TABULAR) are bonded by penalty springs
//!   in every translation direction between each slave node and its closest master point
//!   (the master facet's shape-function weights, reference configuration), of stiffness
//!   `BOND_PENALTY` x the largest diagonal stiffness of the nodes involved: stiff enough that
//!   the bond's compliance changes the low frequencies by about 1e-3 relatively, soft enough
//!   not to hurt the factorisation. Other pairs (wheel-rail HARD/HERTZ) are ignored, with a
//!   warning in the result: the modes are the structure's.
//! - **Element stiffness.** Every kernel is linear about the reference state (small strain,
//!   elastic constants of the material, plastic laws by their elastic part), so a column of
//!   an element's stiffness is exactly its internal force for a unit nodal displacement
//!   (unit probes, no finite-difference error). CPS4R and C3D8R carry their hourglass
//!   stiffness. SPRINGA: k n n^T along the reference axis (a bolt pretension's geometric
//!   stiffness is not included). Dashpots are ignored (undamped modes).
//! - **Eigen-solution: shift-invert Lanczos.** With M = L L^T (L is diagonal sqrt(m) except
//!   for the rigid blocks, whose L = V sqrt(D) from their eigen-decomposition keeps only
//!   positive-mass directions), the operator B = L^T (K - sigma M)^-1 L is symmetric, of the
//!   size of the massive dofs, with eigenvalues mu = 1 / (lambda - sigma): the largest mu are
//!   the lambda nearest sigma. faer's thick-restart Lanczos finds them; phi =
//!   (K - sigma M)^-1 L y / mu is the mode (y^T y = 1 gives phi^T M phi = 1). Massless dofs
//!   with stiffness (a spring-only node's rotation, a tied node's free rotation) are thus
//!   condensed statically and exactly by the factorisation: they need no fictitious mass.
//!   Default shift sigma = -1e-8 max(K_ii / M_ii) (below zero so that free-free models with
//!   rigid modes at 0 Hz factorise; K - sigma M is then SPD and a sparse Cholesky is used).
//!   A positive step shift s (cycles/time)^2 uses sigma = (2 pi)^2 s and a sparse LU: the
//!   modes nearest the shift are found.
//! - **Filters.** With a minimum frequency the search is repeated for as many more modes as
//!   fell below it; modes above the maximum are dropped.
//! - Deterministic: fixed start vector, sequential faer calls.

use crate::engine::block::StiffnessContext;
use crate::engine::Engine;
use crate::error::{DeckError, Error};
use crate::model::{Model, PressureOverclosure, Step, SurfaceKind};
use faer::dyn_stack::{MemBuffer, MemStack};
use faer::linalg::solvers::Solve;
use faer::matrix_free::eigen::{
    partial_self_adjoint_eigen, partial_self_adjoint_eigen_scratch, PartialEigenParams,
};
use faer::matrix_free::LinOp;
use faer::sparse::{SparseColMat, Triplet};
use faer::{Mat, MatMut, MatRef, Par};

/// Penalty stiffness of a bonded (no separation) contact, relative to the largest diagonal
/// stiffness of the slave and master nodes.
pub const BOND_PENALTY: f64 = 1e3;

/// Default shift as a fraction of the largest K_ii / M_ii (minus sign applied).
const DEFAULT_SHIFT_FRACTION: f64 = 1e-8;

/// Lanczos convergence tolerance on the residual of the operator's eigenpairs.
const LANCZOS_TOLERANCE: f64 = 1e-12;

/// faer's smallest Lanczos subspace (`MIN_DIM` in faer's operator::eigen).
const LANCZOS_MIN_DIM: usize = 32;

/// Natural modes of a model.
#[derive(Clone, Debug, Default)]
pub struct Modes {
    /// Natural frequencies in Hz, ascending.
    pub frequencies: Vec<f64>,
    /// Eigenvalues omega^2 (rad/s)^2, same order (rigid modes may be a small negative
    /// round-off; their frequency is reported as 0).
    pub eigenvalues: Vec<f64>,
    /// Per mode, translation of every model node (fixed and absent dofs zero), normalised
    /// to phi^T M phi = 1 with the lumped mass.
    pub shapes: Vec<Vec<[f64; 3]>>,
    /// Per mode, rotation of every model node (zero where the node has no rotations).
    pub rotations: Vec<Vec<[f64; 3]>>,
    /// Participation factors Gamma_d = phi^T M r_d for a unit rigid translation r_d in x, y, z.
    pub participation: Vec<[f64; 3]>,
    /// Effective modal masses Gamma_d^2 (mass-normalised modes).
    pub effective_mass: Vec<[f64; 3]>,
    /// Mass that moves with a unit rigid translation in x, y, z (free dofs only): the sum of
    /// the effective masses of all modes.
    pub free_mass: [f64; 3],
    /// Number of dofs of the eigenproblem (after constraints and drops).
    pub dof_count: usize,
    /// Shift sigma used, (rad/s)^2.
    pub shift: f64,
    /// Things the extraction noticed and accepted (ignored contact pairs, ...).
    pub warnings: Vec<String>,
}

fn error(step: &Step, message: impl Into<String>) -> Error {
    Error::Deck(DeckError::new(
        step.origin.clone(),
        Some("*Frequency"),
        message,
    ))
}

/// Assemble and factorise `step`'s shifted operator without extracting modes: what
/// `railfe check` needs to know the step will start.
pub fn factorise(engine: &Engine, model: &Model, step: &Step) -> Result<(), Error> {
    let (_, system, sigma) = system_and_shift(engine, model, step, &mut Vec::new())?;
    ShiftInvert::new(&system, sigma).map_err(|m| error(step, m))?;
    Ok(())
}

/// The step's constrained stiffness and mass, and the Lanczos shift: the one asked for,
/// or a small negative fraction of the largest stiffness-to-mass ratio (so rigid-body
/// modes factorise).
fn system_and_shift(
    engine: &Engine,
    model: &Model,
    step: &Step,
    warnings: &mut Vec<String>,
) -> Result<(DofMap, System, f64), Error> {
    let Some(request) = &step.frequency else {
        return Err(error(step, "the step is not a *Frequency step"));
    };
    let dofs = DofMap::build(engine, model, step)?;
    let mut system = assemble(engine, model, &dofs, warnings);
    system.drop_empty();
    let n = system.n;
    if n == 0 || system.mass_columns.is_empty() {
        return Err(error(
            step,
            "the model has no free dof with mass: nothing can vibrate",
        ));
    }
    let ratio = (0..n)
        .filter(|&i| system.mass_diag[i] > 0.0)
        .map(|i| system.stiff_diag[i] / system.mass_diag[i])
        .fold(0.0f64, f64::max);
    let sigma = match request.shift {
        Some(s) if s > 0.0 => (2.0 * std::f64::consts::PI).powi(2) * s,
        _ if ratio > 0.0 => -DEFAULT_SHIFT_FRACTION * ratio,
        _ => -1.0,
    };
    Ok((dofs, system, sigma))
}

/// Natural frequencies and modes of the prepared model under `step`'s boundary conditions.
/// `step.frequency` must be set.
pub fn extract(engine: &Engine, model: &Model, step: &Step) -> Result<Modes, Error> {
    let Some(request) = &step.frequency else {
        return Err(error(step, "the step is not a *Frequency step"));
    };
    let mut warnings = Vec::new();
    let (dofs, system, sigma) = system_and_shift(engine, model, step, &mut warnings)?;
    let n = system.n;
    let m = system.mass_columns.len();
    let op = ShiftInvert::new(&system, sigma).map_err(|m| error(step, m))?;

    let wanted = request.num_eigen.max(1);
    let fmin = request.min_frequency;
    let fmax = request.max_frequency;
    let mut ask = wanted;
    let (lambda, vectors) = loop {
        let ask_now = ask.min(m);
        let (lambda, vectors) = op.lowest(ask_now, sigma);
        let below = lambda
            .iter()
            .filter(|&&l| fmin.is_some_and(|f| frequency_of(l) < f))
            .count();
        if below == 0 || ask_now == m || ask >= wanted + below {
            break (lambda, vectors);
        }
        ask = wanted + below;
    };
    if lambda.len() < ask.min(m) {
        warnings.push(format!(
            "Lanczos converged {} of the {} modes asked for",
            lambda.len(),
            ask.min(m)
        ));
    }
    if request.num_eigen > m {
        warnings.push(format!(
            "*Frequency asks for {} modes; the model has {m} dofs with mass",
            request.num_eigen
        ));
    }

    let mut modes = Modes {
        dof_count: n,
        shift: sigma,
        free_mass: [0.0; 3],
        ..Default::default()
    };
    for d in 0..3 {
        let r = system.rigid_translation(&dofs, d);
        let mr = system.mass_times(&r);
        modes.free_mass[d] = r.iter().zip(&mr).map(|(a, b)| a * b).sum();
    }
    let mut order: Vec<usize> = (0..lambda.len()).collect();
    order.sort_by(|&a, &b| lambda[a].total_cmp(&lambda[b]));
    let rigid_r: Vec<Vec<f64>> = (0..3)
        .map(|d| system.mass_times(&system.rigid_translation(&dofs, d)))
        .collect();
    for k in order {
        let f = frequency_of(lambda[k]);
        if fmin.is_some_and(|lo| f < lo) || fmax.is_some_and(|hi| f > hi) {
            continue;
        }
        if modes.frequencies.len() == wanted {
            break;
        }
        let phi = &vectors[k];
        let gamma: [f64; 3] =
            std::array::from_fn(|d| phi.iter().zip(&rigid_r[d]).map(|(a, b)| a * b).sum());
        let (shape, rotation) = dofs.expand(phi, &system.keep_map, engine.node_count());
        modes.frequencies.push(f);
        modes.eigenvalues.push(lambda[k]);
        modes.shapes.push(shape);
        modes.rotations.push(rotation);
        modes.participation.push(gamma);
        modes.effective_mass.push(gamma.map(|g| g * g));
    }
    modes.warnings = warnings;
    Ok(modes)
}

fn frequency_of(lambda: f64) -> f64 {
    lambda.max(0.0).sqrt() / (2.0 * std::f64::consts::PI)
}

/// How each model dof (node, component 0..6) is expressed in the candidate unknowns: a
/// list of (unknown, coefficient); empty for fixed or absent dofs.
struct DofMap {
    expr: Vec<Vec<(u32, f64)>>,
    /// Number of candidate unknowns.
    count: usize,
    /// For each candidate unknown: node and component.
    owner: Vec<(u32, u8)>,
    planar: bool,
}

/// Translation components and rotation components of a model.
fn components(planar: bool) -> (&'static [u8], &'static [u8]) {
    if planar {
        (&[0, 1], &[5])
    } else {
        (&[0, 1, 2], &[3, 4, 5])
    }
}

impl DofMap {
    fn build(engine: &Engine, model: &Model, step: &Step) -> Result<DofMap, Error> {
        let n_nodes = engine.node_count();
        let planar = engine.planar;
        let (trans, rots) = components(planar);
        let mut has_rotation = vec![false; n_nodes];
        for b in engine.blocks.iter().filter(|b| b.moment_slots() > 0) {
            for i in 0..b.len() {
                for &n in b.nodes(i) {
                    has_rotation[n as usize] = true;
                }
            }
        }
        for (n, j) in engine.inertia.iter().enumerate() {
            if j.iter().any(|&v| v > 0.0) {
                has_rotation[n] = true;
            }
        }
        for body in &engine.rigid {
            has_rotation[body.ref_node] = true;
        }
        let mut fixed = vec![[false; 6]; n_nodes];
        for bc in model.boundaries.iter().chain(&step.boundaries) {
            if bc.value != 0.0 {
                return Err(Error::Deck(DeckError::new(
                    bc.origin.clone(),
                    Some("*Boundary"),
                    format!(
                        "a *Frequency step needs zero-valued boundary conditions (this one prescribes {}): modes are about the reference state",
                        bc.value
                    ),
                )));
            }
            for &n in &bc.nodes {
                for d in bc.first_dof..=bc.last_dof {
                    fixed[n][(d - 1) as usize] = true;
                }
            }
        }
        // Nodes whose dofs are expressed by others.
        let mut dependent = vec![false; n_nodes];
        for body in &engine.rigid {
            for &n in &body.nodes {
                dependent[n as usize] = true;
            }
        }
        let mut tied_translation = vec![false; n_nodes];
        for &s in &engine.ties.slaves {
            tied_translation[s as usize] = true;
        }
        let mut map = DofMap {
            expr: vec![Vec::new(); 6 * n_nodes],
            count: 0,
            owner: Vec::new(),
            planar,
        };
        for n in 0..n_nodes {
            let active = trans
                .iter()
                .filter(|_| !tied_translation[n])
                .chain(rots.iter().filter(|_| has_rotation[n]));
            for &c in active {
                if dependent[n] {
                    continue;
                }
                if fixed[n][c as usize] {
                    continue;
                }
                if engine.equations.dependent_index(n, c as usize).is_some() {
                    continue; // an *Equation expresses it (below)
                }
                map.expr[6 * n + c as usize] = vec![(map.count as u32, 1.0)];
                map.owner.push((n as u32, c));
                map.count += 1;
            }
        }
        let refuse_fixed = |n: usize, what: &str| -> Result<(), Error> {
            if fixed[n].iter().any(|&f| f) {
                return Err(error(
                    step,
                    format!(
                        "node {} is {what} and has a boundary condition: a *Frequency step fixes independent dofs only (fix the reference or master node instead)",
                        engine.mesh.node_name(n)
                    ),
                ));
            }
            Ok(())
        };
        // Rigid members: u = u_r + theta_r x o, theta = theta_r.
        for body in &engine.rigid {
            let r = body.ref_node;
            for (i, &n) in body.nodes.iter().enumerate() {
                let n = n as usize;
                refuse_fixed(n, "part of a rigid body")?;
                let o = body.offsets[i];
                // Rows: u_x = u_rx + th_y o_z - th_z o_y, ... (cross product th x o).
                let rows: [[(usize, f64); 3]; 3] = [
                    [(0, 1.0), (4, o[2]), (5, -o[1])],
                    [(1, 1.0), (5, o[0]), (3, -o[2])],
                    [(2, 1.0), (3, o[1]), (4, -o[0])],
                ];
                for &c in trans {
                    let mut e = Vec::new();
                    for &(rc, coef) in &rows[c as usize] {
                        if coef != 0.0 {
                            map.add_scaled(&mut e, 6 * r + rc, coef);
                        }
                    }
                    map.expr[6 * n + c as usize] = e;
                }
                if has_rotation[n] {
                    for &c in rots {
                        map.expr[6 * n + c as usize] = map.expr[6 * r + c as usize].clone();
                    }
                }
            }
        }
        // Tie slaves: u_s = sum w_i u_i (masters may be rigid members, resolved above).
        for (k, &s) in engine.ties.slaves.iter().enumerate() {
            let s = s as usize;
            if fixed[s][..3].iter().any(|&f| f) {
                refuse_fixed(s, "a tied slave")?;
            }
            for &c in trans {
                let mut e = Vec::new();
                for i in 0..4 {
                    let w = engine.ties.weights[k][i];
                    if w != 0.0 {
                        let mnode = engine.ties.masters[k][i] as usize;
                        map.add_scaled(&mut e, 6 * mnode + c as usize, w);
                    }
                }
                map.expr[6 * s + c as usize] = e;
            }
        }
        // *Equation dependents: u_s = sum w_j u_j over independent dofs (resolved by the
        // engine; their masters are neither rigid members nor tie slaves).
        let eqs = &engine.equations;
        for (i, &(s, sd)) in eqs.dependent.iter().enumerate() {
            let mut e = Vec::new();
            for &(n, d, w) in &eqs.terms[i] {
                map.add_scaled(&mut e, 6 * n as usize + d as usize, w);
            }
            map.expr[6 * s as usize + sd as usize] = e;
        }
        Ok(map)
    }

    /// e += coef * expr[dof], merging equal unknowns.
    fn add_scaled(&self, e: &mut Vec<(u32, f64)>, dof: usize, coef: f64) {
        for &(p, c) in &self.expr[dof] {
            match e.iter_mut().find(|(q, _)| *q == p) {
                Some(x) => x.1 += coef * c,
                None => e.push((p, coef * c)),
            }
        }
    }

    /// Nodal translations and rotations of a vector over the kept unknowns.
    fn expand(
        &self,
        x: &[f64],
        keep_map: &[Option<u32>],
        n_nodes: usize,
    ) -> (Vec<[f64; 3]>, Vec<[f64; 3]>) {
        let mut u = vec![[0.0; 3]; n_nodes];
        let mut r = vec![[0.0; 3]; n_nodes];
        for n in 0..n_nodes {
            for c in 0..6 {
                let v: f64 = self.expr[6 * n + c]
                    .iter()
                    .filter_map(|&(p, coef)| keep_map[p as usize].map(|i| coef * x[i as usize]))
                    .sum();
                if c < 3 {
                    u[n][c] = v;
                } else {
                    r[n][c - 3] = v;
                }
            }
        }
        (u, r)
    }
}

/// The assembled eigenproblem over the candidate (then kept) unknowns.
struct System {
    n: usize,
    /// Stiffness triplets (full, both triangles), summed by faer.
    stiffness: Vec<(u32, u32, f64)>,
    stiff_diag: Vec<f64>,
    /// Diagonal lumped mass (zero for rigid-body reference dofs, which are in `blocks`).
    mass_diag: Vec<f64>,
    /// Dense mass blocks of rigid bodies: unknowns and row-major values.
    blocks: Vec<(Vec<u32>, Vec<f64>)>,
    /// Columns of L (M = L L^T): (row, value) lists.
    mass_columns: Vec<Vec<(u32, f64)>>,
    /// Candidate unknown -> kept unknown.
    keep_map: Vec<Option<u32>>,
    /// Kept unknown -> (node, component).
    owner: Vec<(u32, u8)>,
}

/// Scatter one element matrix (over the model dofs `dofs`, row-major `ke`) into `out`.
fn scatter(
    map: &DofMap,
    dofs: &[usize],
    ke: &[f64],
    out: &mut Vec<(u32, u32, f64)>,
    full_diag: &mut [f64],
) {
    let n = dofs.len();
    for a in 0..n {
        full_diag[dofs[a]] += ke[a * n + a];
        for b in 0..n {
            let k = ke[a * n + b];
            if k == 0.0 {
                continue;
            }
            for &(p, ca) in &map.expr[dofs[a]] {
                for &(q, cb) in &map.expr[dofs[b]] {
                    out.push((p, q, ca * k * cb));
                }
            }
        }
    }
}

fn assemble(engine: &Engine, model: &Model, map: &DofMap, warnings: &mut Vec<String>) -> System {
    let mut trip = Vec::new();
    let mut full_diag = vec![0.0; 6 * engine.node_count()];
    let ctx = StiffnessContext {
        x0: &engine.x0,
        laws: &engine.laws,
        materials: &engine.materials,
        planar: engine.planar,
    };
    for b in &engine.blocks {
        for i in 0..b.len() {
            let ke = b.stiffness(i, &ctx);
            if !ke.dofs.is_empty() {
                scatter(map, &ke.dofs, &ke.k, &mut trip, &mut full_diag);
            }
        }
    }
    bonded_contact(engine, model, map, &full_diag, &mut trip, warnings);

    // Mass: diagonal for ordinary dofs, dense blocks for rigid bodies.
    let mut mass_diag = vec![0.0; map.count];
    for (p, &(n, c)) in map.owner.iter().enumerate() {
        let n = n as usize;
        mass_diag[p] = if c < 3 {
            engine.mass[n]
        } else {
            engine.inertia[n][(c - 3) as usize]
        };
    }
    // *Equation dependents' mass, lumped on their masters as the explicit step does.
    let eqs = &engine.equations;
    for (m, &(n, d)) in eqs.masters.iter().enumerate() {
        if let [(p, _)] = map.expr[6 * n as usize + d as usize][..] {
            let own = crate::engine::equation::EquationSet::own_mass(
                &engine.mass,
                &engine.inertia,
                n as usize,
                d as usize,
            );
            mass_diag[p as usize] += eqs.master_mass(m, &engine.mass, &engine.inertia) - own;
        }
    }
    let mut blocks = Vec::new();
    for body in &engine.rigid {
        let r = body.ref_node;
        let pr = &body.props;
        let s = pr.first_moment;
        // T = 1/2 m |v|^2 + v . (w x S)... : M_u_theta = -[S]x, M_theta_theta = J.
        let mut full = [[0.0; 6]; 6];
        for d in 0..3 {
            full[d][d] = pr.mass;
            for e in 0..3 {
                full[3 + d][3 + e] = pr.inertia[d][e];
            }
        }
        let sx = [[0.0, -s[2], s[1]], [s[2], 0.0, -s[0]], [-s[1], s[0], 0.0]];
        for d in 0..3 {
            for e in 0..3 {
                full[d][3 + e] = -sx[d][e];
                full[3 + e][d] = -sx[d][e];
            }
        }
        let mut unknowns = Vec::new();
        let mut comps = Vec::new();
        for c in 0..6 {
            if let [(p, _)] = map.expr[6 * r + c][..] {
                unknowns.push(p);
                comps.push(c);
            }
        }
        let values: Vec<f64> = comps
            .iter()
            .flat_map(|&a| comps.iter().map(move |&b| full[a][b]))
            .collect();
        for (i, &p) in unknowns.iter().enumerate() {
            mass_diag[p as usize] = values[i * comps.len() + i];
        }
        blocks.push((unknowns, values));
    }
    let mut stiff_diag = vec![0.0; map.count];
    for &(p, q, k) in &trip {
        if p == q {
            stiff_diag[p as usize] += k;
        }
    }
    System {
        n: map.count,
        stiffness: trip,
        stiff_diag,
        mass_diag,
        blocks,
        mass_columns: Vec::new(),
        keep_map: (0..map.count as u32).map(Some).collect(),
        owner: map.owner.clone(),
    }
}

/// Penalty bonds of the `no separation` contact pairs; other pairs are reported ignored.
fn bonded_contact(
    engine: &Engine,
    model: &Model,
    map: &DofMap,
    full_diag: &[f64],
    trip: &mut Vec<(u32, u32, f64)>,
    warnings: &mut Vec<String>,
) {
    let nd = if map.planar { 2 } else { 3 };
    let mut scratch_diag = vec![0.0; full_diag.len()];
    for cp in &model.contact_pairs {
        let bonded = match &model.interactions[cp.interaction].behavior {
            PressureOverclosure::Hard { no_separation } => *no_separation,
            PressureOverclosure::Tabular { no_separation, .. } => *no_separation,
            PressureOverclosure::Hertz { .. } => false,
        };
        if !bonded {
            warnings.push(format!(
                "{}: contact pair {} is ignored by the *Frequency step (only no-separation contact is bonded)",
                cp.origin, cp.name
            ));
            continue;
        }
        let (Some(slave), Some(master)) = (
            model.surfaces.get(&cp.slave),
            model.surfaces.get(&cp.master),
        ) else {
            continue; // the reader checked the names
        };
        let facets = master_facets(model, master);
        let mut unbonded = 0usize;
        for s in crate::engine::prepare::surface_nodes(model, slave) {
            let Some((nodes, weights)) = closest_point(&engine.x0, &facets, engine.x0[s]) else {
                unbonded += 1;
                continue;
            };
            if nodes.contains(&s) {
                continue;
            }
            let stiff = |n: usize| (0..nd).map(|d| full_diag[6 * n + d]).fold(0.0, f64::max);
            let local = nodes.iter().map(|&n| stiff(n)).fold(stiff(s), f64::max);
            let k = BOND_PENALTY * local;
            // Gap g = u_s - sum w_i u_i per direction; energy k/2 g^2.
            let mut coeffs = vec![1.0];
            coeffs.extend(weights.iter().map(|w| -w));
            let all: Vec<usize> = std::iter::once(s).chain(nodes.iter().copied()).collect();
            for d in 0..nd {
                let dofs: Vec<usize> = all.iter().map(|&n| 6 * n + d).collect();
                let m = dofs.len();
                let ke: Vec<f64> = (0..m * m)
                    .map(|i| k * coeffs[i / m] * coeffs[i % m])
                    .collect();
                scatter(map, &dofs, &ke, trip, &mut scratch_diag);
            }
        }
        if unbonded > 0 {
            warnings.push(format!(
                "{}: contact pair {}: {unbonded} slave node(s) project on no master facet and are not bonded",
                cp.origin, cp.name
            ));
        }
    }
}

/// Node lists of the facets of a master surface (element faces; a node surface has none).
fn master_facets(model: &Model, surface: &crate::model::Surface) -> Vec<Vec<usize>> {
    let SurfaceKind::Element(faces) = &surface.kind else {
        return Vec::new();
    };
    faces
        .iter()
        .filter_map(|&(e, face)| crate::engine::tie::facet_nodes(model, e, face))
        .collect()
}

/// The master point nearest to `p` (reference configuration): facet nodes and weights.
fn closest_point(
    x0: &[[f64; 3]],
    facets: &[Vec<usize>],
    p: [f64; 3],
) -> Option<(Vec<usize>, Vec<f64>)> {
    use crate::contact::geometry::{project_on_quad, project_on_segment};
    let mut best: Option<(f64, usize, Vec<f64>)> = None;
    for (f, nodes) in facets.iter().enumerate() {
        let (gap, weights) = if nodes.len() == 4 {
            let x: [[f64; 3]; 4] = std::array::from_fn(|k| x0[nodes[k]]);
            let Some(q) = project_on_quad(p, &x) else {
                continue;
            };
            (q.gap, q.weights.to_vec())
        } else {
            let (a, b) = (x0[nodes[0]], x0[nodes[1]]);
            let Some(s) = project_on_segment([p[0], p[1]], [a[0], a[1]], [b[0], b[1]]) else {
                continue;
            };
            (s.gap, vec![1.0 - s.xi, s.xi])
        };
        if best.as_ref().is_none_or(|b| gap.abs() < b.0) {
            best = Some((gap.abs(), f, weights));
        }
    }
    best.map(|(_, f, w)| (facets[f].clone(), w))
}

impl System {
    /// Drop unknowns with neither mass nor stiffness, renumber, and build L (M = L L^T).
    fn drop_empty(&mut self) {
        let mut keep_map = vec![None; self.n];
        let mut count = 0u32;
        let mut owner = Vec::new();
        for i in 0..self.n {
            if self.stiff_diag[i] != 0.0 || self.mass_diag[i] != 0.0 {
                keep_map[i] = Some(count);
                owner.push(self.owner[i]);
                count += 1;
            }
        }
        let remap = |p: u32| keep_map[p as usize];
        self.stiffness = self
            .stiffness
            .iter()
            .filter_map(|&(p, q, k)| Some((remap(p)?, remap(q)?, k)))
            .collect();
        let pick = |v: &[f64]| -> Vec<f64> {
            (0..self.n)
                .filter(|&i| keep_map[i].is_some())
                .map(|i| v[i])
                .collect()
        };
        self.stiff_diag = pick(&self.stiff_diag);
        let mut in_block = vec![false; self.n];
        for (u, _) in &self.blocks {
            for &p in u {
                in_block[p as usize] = true;
            }
        }
        let diag_only: Vec<f64> = (0..self.n)
            .map(|i| if in_block[i] { 0.0 } else { self.mass_diag[i] })
            .collect();
        self.mass_diag = pick(&self.mass_diag);
        let diag_only = pick(&diag_only);
        self.blocks = self
            .blocks
            .iter()
            .map(|(u, v)| {
                let size = u.len();
                let kept: Vec<usize> = (0..size).filter(|&i| remap(u[i]).is_some()).collect();
                let values = kept
                    .iter()
                    .flat_map(|&a| kept.iter().map(move |&b| v[a * size + b]))
                    .collect();
                (
                    kept.iter().map(|&i| remap(u[i]).unwrap_or(0)).collect(),
                    values,
                )
            })
            .collect();
        self.n = count as usize;
        self.keep_map = keep_map;
        self.owner = owner;
        self.mass_columns.clear();
        for (i, &m) in diag_only.iter().enumerate() {
            if m > 0.0 {
                self.mass_columns.push(vec![(i as u32, m.sqrt())]);
            }
        }
        for (u, v) in &self.blocks {
            let size = u.len();
            if size == 0 {
                continue;
            }
            let a = nalgebra::DMatrix::from_row_slice(size, size, v);
            let eig = nalgebra::SymmetricEigen::new(a);
            let top = eig.eigenvalues.iter().cloned().fold(0.0f64, f64::max);
            for (j, &d) in eig.eigenvalues.iter().enumerate() {
                if d > 1e-12 * top {
                    let s = d.sqrt();
                    self.mass_columns.push(
                        (0..size)
                            .map(|i| (u[i], eig.eigenvectors[(i, j)] * s))
                            .collect(),
                    );
                }
            }
        }
    }

    /// M x over the kept unknowns.
    fn mass_times(&self, x: &[f64]) -> Vec<f64> {
        let mut y = vec![0.0; self.n];
        for col in &self.mass_columns {
            let t: f64 = col.iter().map(|&(i, l)| l * x[i as usize]).sum();
            for &(i, l) in col {
                y[i as usize] += l * t;
            }
        }
        y
    }

    /// The kept-unknown vector of a unit rigid translation along `d` (rotations zero).
    fn rigid_translation(&self, map: &DofMap, d: usize) -> Vec<f64> {
        let _ = map;
        self.owner
            .iter()
            .map(|&(_, c)| if c as usize == d { 1.0 } else { 0.0 })
            .collect()
    }
}

enum Factor {
    Cholesky(faer::sparse::linalg::solvers::Llt<usize, f64>),
    Lu(Box<faer::sparse::linalg::solvers::Lu<usize, f64>>),
}

/// B = L^T (K - sigma M)^-1 L.
struct ShiftInvert {
    factor: Factor,
    columns: Vec<Vec<(u32, f64)>>,
    n: usize,
}

impl std::fmt::Debug for ShiftInvert {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "ShiftInvert({} x {})", self.columns.len(), self.n)
    }
}

impl ShiftInvert {
    fn new(system: &System, sigma: f64) -> Result<ShiftInvert, String> {
        let n = system.n;
        let mut trip: Vec<Triplet<usize, usize, f64>> = system
            .stiffness
            .iter()
            .map(|&(p, q, k)| Triplet::new(p as usize, q as usize, k))
            .collect();
        for col in &system.mass_columns {
            for &(i, li) in col {
                for &(j, lj) in col {
                    trip.push(Triplet::new(i as usize, j as usize, -sigma * li * lj));
                }
            }
        }
        let a = SparseColMat::<usize, f64>::try_new_from_triplets(n, n, &trip)
            .map_err(|e| format!("assembling K - sigma M: {e:?}"))?;
        let factor = if sigma <= 0.0 {
            Factor::Cholesky(a.sp_cholesky(faer::Side::Lower).map_err(|e| {
                format!("K - sigma M is not positive definite ({e:?}): a mechanism without mass (a massless node or rotation with no stiffness holding it)")
            })?)
        } else {
            Factor::Lu(Box::new(a.sp_lu().map_err(|e| {
                format!("K - sigma M is singular at the shift ({e:?})")
            })?))
        };
        Ok(ShiftInvert {
            factor,
            columns: system.mass_columns.clone(),
            n,
        })
    }

    fn solve(&self, rhs: &mut Mat<f64>) {
        match &self.factor {
            Factor::Cholesky(f) => f.solve_in_place(rhs.as_mut()),
            Factor::Lu(f) => f.solve_in_place(rhs.as_mut()),
        }
    }

    /// (K - sigma M)^-1 L y.
    fn lift(&self, y: MatRef<'_, f64>) -> Mat<f64> {
        let mut z = Mat::<f64>::zeros(self.n, y.ncols());
        for c in 0..y.ncols() {
            for (j, col) in self.columns.iter().enumerate() {
                let v = y[(j, c)];
                for &(i, l) in col {
                    z[(i as usize, c)] += l * v;
                }
            }
        }
        self.solve(&mut z);
        z
    }

    /// The `k` eigenvalues lambda nearest sigma and their mass-normalised vectors.
    fn lowest(&self, k: usize, sigma: f64) -> (Vec<f64>, Vec<Vec<f64>>) {
        let m = self.columns.len();
        // faer's Lanczos needs a subspace smaller than the problem; small problems are
        // solved densely: B column by column, then a symmetric eigen-decomposition.
        if m <= (2 * LANCZOS_MIN_DIM).max(2 * k) {
            return self.lowest_dense(k, sigma);
        }
        let params = PartialEigenParams::default();
        let mut mem = MemBuffer::new(partial_self_adjoint_eigen_scratch::<f64>(
            self,
            k,
            Par::Seq,
            params,
        ));
        let mut vecs = Mat::<f64>::zeros(m, k);
        let mut vals = vec![0.0; k];
        // Deterministic pseudo-random start, so no mode is missed by symmetry.
        let mut state = 0x2545_f491_4f6c_dd1du64;
        let v0 = Mat::<f64>::from_fn(m, 1, |_, _| {
            state = state
                .wrapping_mul(6_364_136_223_846_793_005)
                .wrapping_add(1_442_695_040_888_963_407);
            (state >> 11) as f64 / (1u64 << 53) as f64 - 0.5
        });
        let info = partial_self_adjoint_eigen(
            vecs.as_mut(),
            &mut vals,
            self,
            v0.col(0),
            LANCZOS_TOLERANCE,
            Par::Seq,
            MemStack::new(&mut mem),
            params,
        );
        let got = info.n_converged_eigen.min(k);
        let z = self.lift(vecs.as_ref().subcols(0, got));
        let mut lambda = Vec::with_capacity(got);
        let mut vectors = Vec::with_capacity(got);
        for j in 0..got {
            let mu = vals[j];
            lambda.push(sigma + 1.0 / mu);
            vectors.push((0..self.n).map(|i| z[(i, j)] / mu).collect());
        }
        (lambda, vectors)
    }
}

impl ShiftInvert {
    /// [`ShiftInvert::lowest`] for small problems, by a dense eigen-decomposition of B.
    fn lowest_dense(&self, k: usize, sigma: f64) -> (Vec<f64>, Vec<Vec<f64>>) {
        let m = self.columns.len();
        let eye = Mat::<f64>::identity(m, m);
        let mut b = Mat::<f64>::zeros(m, m);
        self.apply(b.as_mut(), eye.as_ref(), Par::Seq, MemStack::new(&mut []));
        let sym = nalgebra::DMatrix::from_fn(m, m, |i, j| 0.5 * (b[(i, j)] + b[(j, i)]));
        let eig = nalgebra::SymmetricEigen::new(sym);
        let mut order: Vec<usize> = (0..m).collect();
        order.sort_by(|&i, &j| eig.eigenvalues[j].total_cmp(&eig.eigenvalues[i]));
        order.truncate(k.min(m));
        let y = Mat::<f64>::from_fn(m, order.len(), |i, j| eig.eigenvectors[(i, order[j])]);
        let z = self.lift(y.as_ref());
        let mut lambda = Vec::new();
        let mut vectors = Vec::new();
        for (j, &o) in order.iter().enumerate() {
            let mu = eig.eigenvalues[o];
            lambda.push(sigma + 1.0 / mu);
            vectors.push((0..self.n).map(|i| z[(i, j)] / mu).collect());
        }
        (lambda, vectors)
    }
}

impl LinOp<f64> for ShiftInvert {
    fn apply_scratch(&self, _rhs_ncols: usize, _par: Par) -> faer::dyn_stack::StackReq {
        faer::dyn_stack::StackReq::EMPTY
    }

    fn nrows(&self) -> usize {
        self.columns.len()
    }

    fn ncols(&self) -> usize {
        self.columns.len()
    }

    fn apply(
        &self,
        mut out: MatMut<'_, f64>,
        rhs: MatRef<'_, f64>,
        _par: Par,
        _stack: &mut MemStack,
    ) {
        let z = self.lift(rhs);
        for c in 0..rhs.ncols() {
            for (j, col) in self.columns.iter().enumerate() {
                out[(j, c)] = col.iter().map(|&(i, l)| l * z[(i as usize, c)]).sum();
            }
        }
    }

    fn conj_apply(
        &self,
        out: MatMut<'_, f64>,
        rhs: MatRef<'_, f64>,
        par: Par,
        stack: &mut MemStack,
    ) {
        self.apply(out, rhs, par, stack);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::deck::reader::read_str;
    use std::f64::consts::PI;

    const E: f64 = 2.1e11;
    const RHO: f64 = 7850.0;

    /// The deck's first step, made a `*Frequency` step for `n` modes. The decks carry a
    /// `*Dynamic` step because the reader still refuses `*Frequency` inside a step (reported
    /// to the lead); the extraction itself does not depend on how the step was read.
    fn frequency_model(deck: &str, n: usize) -> (Engine, Model, Step) {
        let deck = format!("{deck}*Step\n*Dynamic, Explicit\n, 1e-3\n*End Step\n");
        let model = read_str(&deck, "test.inp").unwrap_or_else(|e| panic!("{e}"));
        let mut step = model.steps[0].clone();
        step.frequency = Some(crate::model::FrequencyStep {
            num_eigen: n,
            min_frequency: None,
            max_frequency: None,
            shift: None,
        });
        let (engine, _) = crate::engine::prepare(&model).unwrap_or_else(|e| panic!("{e}"));
        (engine, model, step)
    }

    fn modes_of(deck: &str, n: usize) -> Modes {
        let (engine, model, step) = frequency_model(deck, n);
        extract(&engine, &model, &step).unwrap_or_else(|e| panic!("{e}"))
    }

    fn rel(a: f64, b: f64) -> f64 {
        (a - b).abs() / b.abs()
    }

    /// A straight B21 (planar) or B31 beam along x of `n` elements, RECT a x b, steel.
    fn beam_deck(etype: &str, n: usize, length: f64, a: f64, boundaries: &str) -> String {
        let mut s = String::from("*Heading\nbeam\n*Node\n");
        for i in 0..=n {
            s += &format!("{}, {}, 0, 0\n", i + 1, length * i as f64 / n as f64);
        }
        s += &format!("*Element, type={etype}, elset=BEAM\n");
        for i in 0..n {
            s += &format!("{}, {}, {}\n", i + 1, i + 1, i + 2);
        }
        s += &format!(
            "*Beam Section, elset=BEAM, material=STEEL, section=RECT\n{a}, {a}\n0., 0., -1.\n*Material, name=STEEL\n*Density\n{RHO}\n*Elastic\n{E}, 0.3\n{boundaries}"
        );
        s
    }

    #[test]
    fn simply_supported_b21_beam_matches_euler_bernoulli() {
        // 2 m steel beam, RECT 0.02 x 0.02 (slenderness L/r = 2 / (0.02/sqrt 12) = 346),
        // 80 elements, pinned ends. Euler-Bernoulli: f_n = (n^2 pi / (2 L^2)) sqrt(EI/(rho A))
        // (e.g. Blevins, Formulas for Natural Frequency and Mode Shape, table 8-1).
        // Tolerance 0.5 %: shear and rotary inertia lower mode 3 by about
        // 0.5 (3 pi r / L)^2 (1 + E/kG) = 0.15 %, the lumped rotary inertia of the elements
        // by (3 pi Le/L)^2/24 = 0.06 %, the mesh by less.
        let (l, a) = (2.0, 0.02);
        let deck = beam_deck("B21", 80, l, a, "*Boundary\n1, 1, 2\n81, 2, 2\n");
        let m = modes_of(&deck, 3);
        let (area, inertia) = (a * a, a.powi(4) / 12.0);
        let c = (E * inertia / (RHO * area)).sqrt();
        for k in 1..=3 {
            let exact = (k * k) as f64 * PI / (2.0 * l * l) * c;
            let f = m.frequencies[k - 1];
            eprintln!(
                "mode {k}: {f} Hz vs {exact} Hz ({:.4} %)",
                100.0 * (f - exact) / exact
            );
            assert!(rel(f, exact) < 5e-3, "mode {k}: {f} vs {exact}");
        }
        // Mass normalisation: phi^T M phi = 1 with the engine's lumped mass.
        let (engine, _, _) = frequency_model(&deck, 3);
        let phi = &m.shapes[0];
        let rot = &m.rotations[0];
        let norm: f64 = (0..engine.node_count())
            .map(|n| {
                engine.mass[n] * (phi[n][0].powi(2) + phi[n][1].powi(2))
                    + engine.inertia[n][2] * rot[n][2].powi(2)
            })
            .sum();
        assert!((norm - 1.0).abs() < 1e-8, "phi^T M phi = {norm}");
    }

    #[test]
    fn free_free_b21_beam_has_rigid_modes_and_first_flexural_mode() {
        // Free-free beam, 1 m RECT 0.02 x 0.02 (L/r = 173), 80 elements: three rigid modes
        // (two translations, one rotation) at 0 Hz, then (4.730^2 / (2 pi L^2)) sqrt(EI/(rho A))
        // (Blevins table 8-1), 0.5 %: the shear correction of the first free-free mode is
        // about 0.5 (4.73 r / L)^2 (1 + E/kG) = 0.08 %.
        let (l, a) = (1.0, 0.02);
        let m = modes_of(&beam_deck("B21", 80, l, a, ""), 5);
        let c = (E * a.powi(4) / 12.0 / (RHO * a * a)).sqrt();
        let exact = 4.730_f64.powi(2) / (2.0 * PI * l * l) * c;
        eprintln!("{:?}", m.frequencies);
        // Rigid modes: "near 0" means below 1e-3 of the first flexural frequency (the shift
        // and round-off leave omega^2 ~ 1e-10 of the largest).
        for k in 0..3 {
            assert!(
                m.frequencies[k] < 1e-3 * exact,
                "rigid mode {k}: {}",
                m.frequencies[k]
            );
        }
        assert!(
            rel(m.frequencies[3], exact) < 5e-3,
            "{} vs {exact}",
            m.frequencies[3]
        );
        // All the mass moves in the rigid translations: the effective masses in x and y
        // over all modes found sum to the total mass (rho A L), to round-off.
        let total = RHO * a * a * l;
        let sum_x: f64 = m.effective_mass.iter().map(|e| e[0]).sum();
        let sum_y: f64 = m.effective_mass.iter().map(|e| e[1]).sum();
        assert!(
            rel(sum_x, total) < 1e-8 && rel(sum_y, total) < 1e-8,
            "{sum_x} {sum_y} {total}"
        );
        assert!(rel(m.free_mass[0], total) < 1e-12);
    }

    #[test]
    fn spring_mass_frequency_is_sqrt_k_over_m() {
        // One SPRINGA (k = 800 N/m) holding a 2 kg MASS along x: f = sqrt(k/m) / (2 pi),
        // 1e-9 (one dof: exact up to round-off).
        let deck = "*Heading\nspring-mass\n*Node\n1, 0, 0, 0\n2, 1, 0, 0\n*Element, type=SPRINGA, elset=S\n1, 1, 2\n*Element, type=MASS, elset=M\n2, 2\n*Spring, elset=S\n800.\n*Mass, elset=M\n2.\n*Boundary\n1, ENCASTRE\n2, 2, 3\n";
        let m = modes_of(deck, 1);
        let exact = (800.0f64 / 2.0).sqrt() / (2.0 * PI);
        assert_eq!(m.frequencies.len(), 1);
        assert!(
            rel(m.frequencies[0], exact) < 1e-9,
            "{} vs {exact}",
            m.frequencies[0]
        );
        // The whole 2 kg participates in x: Gamma^2 = m.
        assert!(rel(m.effective_mass[0][0], 2.0) < 1e-9);
        assert_eq!(m.dof_count, 1);
    }

    #[test]
    fn b31_cantilever_bends_and_twists_as_beam_theory() {
        // 1 m steel cantilever, RECT 0.02 x 0.04 (a along n1, b along n2), 60 B31
        // elements. First bending in each plane: (1.8751^2 / (2 pi L^2)) sqrt(EI/(rho A))
        // (Blevins table 8-1), 0.5 % (shear: 0.5 (1.875 r/L)^2 (1 + E/kG) < 0.05 %).
        let (l, a, b): (f64, f64, f64) = (1.0, 0.02, 0.04);
        let mut s = String::from("*Heading\nb31\n*Node\n");
        let n = 60;
        for i in 0..=n {
            s += &format!("{}, {}, 0, 0\n", i + 1, l * i as f64 / n as f64);
        }
        s += "*Element, type=B31, elset=BEAM\n";
        for i in 0..n {
            s += &format!("{}, {}, {}\n", i + 1, i + 1, i + 2);
        }
        s += &format!("*Beam Section, elset=BEAM, material=STEEL, section=RECT\n{a}, {b}\n0., 0., -1.\n*Material, name=STEEL\n*Density\n{RHO}\n*Elastic\n{E}, 0.3\n*Boundary\n1, ENCASTRE\n");
        let m = modes_of(&s, 2);
        let area = a * b;
        let i_soft = b * a.powi(3) / 12.0;
        let i_stiff = a * b.powi(3) / 12.0;
        let f = |i: f64| 1.8751_f64.powi(2) / (2.0 * PI * l * l) * (E * i / (RHO * area)).sqrt();
        eprintln!("{:?} vs {} {}", m.frequencies, f(i_soft), f(i_stiff));
        assert!(rel(m.frequencies[0], f(i_soft)) < 5e-3);
        assert!(rel(m.frequencies[1], f(i_stiff)) < 5e-3);
    }

    #[test]
    fn nonzero_boundary_is_refused() {
        let deck = "*Heading\nx\n*Node\n1, 0, 0, 0\n2, 1, 0, 0\n*Element, type=SPRINGA, elset=S\n1, 1, 2\n*Element, type=MASS, elset=M\n2, 2\n*Spring, elset=S\n800.\n*Mass, elset=M\n2.\n*Boundary\n1, ENCASTRE\n2, 2, 2, 0.1\n";
        let (engine, model, step) = frequency_model(deck, 1);
        let e = extract(&engine, &model, &step).unwrap_err().to_string();
        assert!(e.contains("zero-valued"), "{e}");
    }
}
