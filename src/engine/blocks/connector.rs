//! SPRINGA and DASHPOTA: axial connectors between two nodes, along their current line
//! (kernels in `element::connector`). A SPRINGA can be a bolt: a pretension holds its
//! force by moving its free length.

use super::{BuildContext, FamilyBuilder};
use crate::element::connector;
use crate::engine::block::{
    Block, ChunkResult, DtContext, ElementBlock, ElementStiffness, ElementValues, OutputInput,
    PassInput, StiffnessContext,
};
use crate::error::DeckError;
use crate::geom;
use crate::model::{ElementType, Property};
use bytemuck::{Pod, Zeroable};

fn positions(conn: &[u32; 2], x0: &[[f64; 3]], u: &[[f64; 3]]) -> [[f64; 3]; 2] {
    std::array::from_fn(|i| {
        let n = conn[i] as usize;
        std::array::from_fn(|d| x0[n][d] + u[n][d])
    })
}

/// Axial force, tension positive, from the force `f2` a connector exerts on its node 2
/// (a stretched connector pulls node 2 back toward node 1).
fn tension(x: &[[f64; 3]; 2], f2: [f64; 3]) -> f64 {
    let d = geom::sub(x[1], x[0]);
    let l = geom::norm(d);
    if l > 0.0 {
        -geom::dot(d, f2) / l
    } else {
        0.0
    }
}

/// Unit vector from node a to node b now (x if they coincide).
fn current_axis(x: &[[f64; 3]; 2]) -> [f64; 3] {
    let d = geom::sub(x[1], x[0]);
    let l = geom::norm(d);
    if l > 0.0 {
        d.map(|x| x / l)
    } else {
        [1.0, 0.0, 0.0]
    }
}

/// The two nodes' masses along the connector's current line.
fn masses(conn: &[u32; 2], ctx: &DtContext) -> (f64, f64) {
    let n = current_axis(&positions(conn, ctx.x0, ctx.u));
    (
        (ctx.node_mass)(conn[0] as usize, n),
        (ctx.node_mass)(conn[1] as usize, n),
    )
}

fn values_of_force(force: f64) -> ElementValues {
    // Connectors report their axial force as S11, as ABAQUS does for SPRINGA/DASHPOTA.
    let mut v = ElementValues::default();
    v.stress[0] = force;
    v
}

#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable)]
pub struct SpringState {
    /// Free length; a pretensioned bolt shortens it.
    pub length0: f64,
    /// Bolt pretension force held in this step (NaN: none, the length stays as it is).
    pub pretension: f64,
    /// Current axial force (tension positive) and stored energy.
    pub force: f64,
    pub strain_energy: f64,
}

impl Default for SpringState {
    fn default() -> Self {
        SpringState {
            length0: 0.0,
            pretension: f64::NAN,
            force: 0.0,
            strain_energy: 0.0,
        }
    }
}

#[derive(Default)]
pub struct SpringBlock {
    pub elements: Vec<usize>,
    pub conn: Vec<[u32; 2]>,
    /// Free length in the reference configuration.
    pub length0: Vec<f64>,
    pub stiffness: Vec<f64>,
}

impl ElementBlock for SpringBlock {
    type State = SpringState;
    const NODES: usize = 2;

    fn element_type(&self) -> ElementType {
        ElementType::SPRINGA
    }
    fn elements(&self) -> &[usize] {
        &self.elements
    }
    fn nodes(&self, i: usize) -> &[u32] {
        &self.conn[i]
    }
    fn initial_state(&self, i: usize) -> SpringState {
        SpringState {
            length0: self.length0[i],
            ..Default::default()
        }
    }

    fn update(
        &self,
        e: usize,
        input: &PassInput,
        st: &mut SpringState,
        forces: &mut [[f64; 3]],
        _moments: &mut [[f64; 3]],
        acc: &mut ChunkResult,
    ) {
        let k = self.stiffness[e];
        let x = positions(&self.conn[e], input.x0, input.u);
        let (_, w_old) = connector::springa_force(&x, st.length0, k);
        acc.energy.strain += w_old - st.strain_energy;
        // A pretensioned bolt: the free length follows the bolt so that its force is the
        // pretension; the energy that shortening puts in is work of the tensioning device.
        if st.pretension.is_finite() {
            st.length0 = geom::norm(geom::sub(x[1], x[0])) - st.pretension / k;
        }
        // f2 is the force the spring exerts on node 2; the internal force (what the node
        // must supply) is its opposite.
        let (f2, w) = connector::springa_force(&x, st.length0, k);
        acc.energy.work += w - w_old;
        forces[0] = f2;
        forces[1] = [-f2[0], -f2[1], -f2[2]];
        st.force = tension(&x, f2);
        st.strain_energy = w;
    }

    fn finish_chunk(&self, mut acc: ChunkResult) -> ChunkResult {
        acc.energy.strain += acc.energy.work;
        acc
    }

    fn stable_increment(&self, i: usize, _st: &SpringState, ctx: &DtContext) -> f64 {
        let (m1, m2) = masses(&self.conn[i], ctx);
        connector::spring_stable_time_increment(self.stiffness[i], m1, m2)
    }

    /// k n n^T between the translations of the two nodes, along the reference line.
    fn stiffness(&self, e: usize, ctx: &StiffnessContext) -> ElementStiffness {
        let c = self.conn[e];
        let x = [ctx.x0[c[0] as usize], ctx.x0[c[1] as usize]];
        // prepare refused coincident nodes, so the axis exists.
        let axis = connector::connector_axis(&x).unwrap_or([1.0, 0.0, 0.0]);
        let nd = if ctx.planar { 2 } else { 3 };
        let n = 2 * nd;
        let mut k = vec![0.0; n * n];
        for a in 0..n {
            for b in 0..n {
                let sign = if (a < nd) == (b < nd) { 1.0 } else { -1.0 };
                k[a * n + b] = sign * self.stiffness[e] * axis[a % nd] * axis[b % nd];
            }
        }
        ElementStiffness {
            dofs: c
                .iter()
                .flat_map(|&node| (0..nd).map(move |d| 6 * node as usize + d))
                .collect(),
            k,
        }
    }

    fn values(&self, _i: usize, st: &SpringState, _input: &OutputInput) -> ElementValues {
        values_of_force(st.force)
    }

    fn set_pretension(&self, st: &mut SpringState, force: f64) -> bool {
        st.pretension = force;
        true
    }
}

#[repr(C)]
#[derive(Clone, Copy, Debug, Default, Pod, Zeroable)]
pub struct DashpotState {
    /// Current axial force (tension positive).
    pub force: f64,
}

#[derive(Default)]
pub struct DashpotBlock {
    pub elements: Vec<usize>,
    pub conn: Vec<[u32; 2]>,
    pub coefficient: Vec<f64>,
    /// Total stiffness of the SPRINGA elements between the same two nodes: a spring and a
    /// dashpot in parallel are one damped oscillator, whose central-difference limit is
    /// below either element's alone.
    pub parallel_stiffness: Vec<f64>,
}

impl ElementBlock for DashpotBlock {
    type State = DashpotState;
    const NODES: usize = 2;

    fn element_type(&self) -> ElementType {
        ElementType::DASHPOTA
    }
    fn elements(&self) -> &[usize] {
        &self.elements
    }
    fn nodes(&self, i: usize) -> &[u32] {
        &self.conn[i]
    }

    fn update(
        &self,
        e: usize,
        input: &PassInput,
        st: &mut DashpotState,
        forces: &mut [[f64; 3]],
        _moments: &mut [[f64; 3]],
        acc: &mut ChunkResult,
    ) {
        let conn = &self.conn[e];
        let x = positions(conn, input.x0, input.u);
        let v: [[f64; 3]; 2] = std::array::from_fn(|i| input.v[conn[i] as usize]);
        let (f2, power) = connector::dashpota_force(&x, &v, self.coefficient[e]);
        forces[0] = f2;
        forces[1] = [-f2[0], -f2[1], -f2[2]];
        st.force = tension(&x, f2);
        acc.energy.viscous += power * input.dt;
    }

    fn stable_increment(&self, i: usize, _st: &DashpotState, ctx: &DtContext) -> f64 {
        let (m1, m2) = masses(&self.conn[i], ctx);
        // With a parallel spring: the damped oscillator's limit
        // (2 / omega)(sqrt(1 + zeta^2) - zeta), zeta = c / (2 m omega).
        connector::spring_dashpot_stable_time_increment(
            self.parallel_stiffness[i],
            self.coefficient[i],
            m1,
            m2,
        )
    }

    /// A dashpot has no stiffness.
    fn stiffness(&self, _e: usize, _ctx: &StiffnessContext) -> ElementStiffness {
        ElementStiffness::default()
    }

    fn values(&self, _i: usize, st: &DashpotState, _input: &OutputInput) -> ElementValues {
        values_of_force(st.force)
    }
}

/// The reference length of a connector; coincident nodes are refused.
fn line_of_action(e: usize, ctx: &BuildContext) -> Result<f64, DeckError> {
    let x: [[f64; 3]; 2] = ctx.coordinates(e);
    let l0 = geom::distance(x[0], x[1]);
    if l0 == 0.0 {
        let el = &ctx.model.elements[e];
        return Err(ctx.error(
            &el.origin,
            format!(
                "element {} ({}) has coincident nodes: an axial connector needs a line of action",
                ctx.model.element_name(e),
                el.etype.name()
            ),
        ));
    }
    Ok(l0)
}

#[derive(Default)]
pub struct SpringBuilder {
    block: SpringBlock,
}

impl FamilyBuilder for SpringBuilder {
    fn types(&self) -> &[ElementType] {
        &[ElementType::SPRINGA]
    }

    fn add(&mut self, e: usize, ctx: &mut BuildContext) -> Result<(), DeckError> {
        if ctx.in_rigid[e] {
            return Ok(());
        }
        let Some(Property::Spring { stiffness }) = ctx.property(e) else {
            return Err(ctx.needs(e, "a *Spring property on its elset"));
        };
        let l0 = line_of_action(e, ctx)?;
        let b = &mut self.block;
        b.elements.push(e);
        b.conn.push(ctx.connectivity(e));
        b.length0.push(l0);
        b.stiffness.push(*stiffness);
        Ok(())
    }

    fn finish(self: Box<Self>) -> Option<Box<dyn Block>> {
        (!self.block.elements.is_empty()).then(|| Box::new(self.block) as Box<dyn Block>)
    }
}

#[derive(Default)]
pub struct DashpotBuilder {
    block: DashpotBlock,
    /// Spring stiffness summed per node pair (smaller node first), taken at the first
    /// dashpot.
    springs: Option<std::collections::HashMap<(usize, usize), f64>>,
}

/// The SPRINGA stiffness between each pair of nodes (outside rigid bodies).
fn springs_by_pair(ctx: &BuildContext) -> std::collections::HashMap<(usize, usize), f64> {
    let mut out = std::collections::HashMap::new();
    for (e, el) in ctx.model.elements.iter().enumerate() {
        if el.etype != ElementType::SPRINGA || ctx.in_rigid[e] || el.nodes.len() != 2 {
            continue;
        }
        if let Some(Property::Spring { stiffness }) = ctx.property(e) {
            let (a, b) = (el.nodes[0].min(el.nodes[1]), el.nodes[0].max(el.nodes[1]));
            *out.entry((a, b)).or_insert(0.0) += stiffness.max(0.0);
        }
    }
    out
}

impl FamilyBuilder for DashpotBuilder {
    fn types(&self) -> &[ElementType] {
        &[ElementType::DASHPOTA]
    }

    fn add(&mut self, e: usize, ctx: &mut BuildContext) -> Result<(), DeckError> {
        if ctx.in_rigid[e] {
            return Ok(());
        }
        let Some(Property::Dashpot { coefficient }) = ctx.property(e) else {
            return Err(ctx.needs(e, "a *Dashpot property on its elset"));
        };
        let coefficient = *coefficient;
        line_of_action(e, ctx)?;
        let springs = self.springs.get_or_insert_with(|| springs_by_pair(ctx));
        let nodes = &ctx.model.elements[e].nodes;
        let pair = (nodes[0].min(nodes[1]), nodes[0].max(nodes[1]));
        let k = springs.get(&pair).copied().unwrap_or(0.0);
        let b = &mut self.block;
        b.elements.push(e);
        b.conn.push(ctx.connectivity(e));
        b.coefficient.push(coefficient);
        b.parallel_stiffness.push(k);
        Ok(())
    }

    fn finish(self: Box<Self>) -> Option<Box<dyn Block>> {
        (!self.block.elements.is_empty()).then(|| Box::new(self.block) as Box<dyn Block>)
    }
}
