//! B21 and B31: linear Timoshenko beams in total form (kernels in `element::beam`), one
//! generic block over the two geometries. A beam can be a bolt: a pretension holds its
//! axial force through a stress-free shortening (ABAQUS's pre-tension section).

use super::{BuildContext, FamilyBuilder};
use crate::element::{beam, section};
use crate::engine::block::{
    gather, Block, ChunkResult, DtContext, ElementBlock, ElementStiffness, ElementValues,
    OutputInput, PassInput, StiffnessContext,
};
use crate::error::DeckError;
use crate::model::{ElementType, Property};
use bytemuck::{Pod, Zeroable};
use std::collections::BTreeMap;

/// A beam section with the stiffness it gives with its material.
pub struct BeamSection {
    pub properties: section::SectionProperties,
    pub stiffness: beam::BeamStiffness,
    pub material: u32,
}

#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable)]
pub struct BeamState {
    /// Current strain energy (linear, total form: 0.5 f.u).
    pub strain_energy: f64,
    /// Bolt pretension: the axial force held in this step (NaN: none, the shortening stays
    /// as it is).
    pub pretension: f64,
    /// The pretension shortening, a stress-free shortening of the element (m) that the
    /// tensioning device put in.
    pub shortening: f64,
}

impl Default for BeamState {
    fn default() -> Self {
        BeamState {
            strain_energy: 0.0,
            pretension: f64::NAN,
            shortening: 0.0,
        }
    }
}

/// A beam geometry as the block sees it: nodal translations and rotations (global frame)
/// in, nodal forces and moments and the section forces out. B21 uses the in-plane part
/// (u1, u2, ur3) and returns zero out-of-plane components.
pub trait BeamKernel: Send + Sync + 'static {
    const TYPE: ElementType;
    /// Element length and unit axis (node 1 to node 2, global frame).
    fn length(&self) -> f64;
    fn axis(&self) -> [f64; 3];
    fn forces(
        &self,
        stiffness: &beam::BeamStiffness,
        u: &[[f64; 3]; 2],
        ur: &[[f64; 3]; 2],
    ) -> ([[f64; 3]; 2], [[f64; 3]; 2], beam::SectionForces);
    fn build(x: [[f64; 3]; 2], n1: [f64; 3]) -> Result<Self, String>
    where
        Self: Sized;
    /// Lumped translational mass per node, and the rotary inertias per node (3 components).
    fn lumped(&self, props: &section::SectionProperties, rho: f64) -> (f64, [[f64; 3]; 2]);
    fn stable_increment(
        &self,
        k: &beam::BeamStiffness,
        props: &section::SectionProperties,
        rho: f64,
    ) -> f64;
    /// The dofs (components of 6 per node) the stiffness is probed in.
    const DOFS: &'static [usize];
}

impl BeamKernel for beam::B21Geometry {
    const TYPE: ElementType = ElementType::B21;
    const DOFS: &'static [usize] = &[0, 1, 5];
    fn length(&self) -> f64 {
        self.length
    }
    fn axis(&self) -> [f64; 3] {
        [self.cos, self.sin, 0.0]
    }
    #[inline]
    fn forces(
        &self,
        stiffness: &beam::BeamStiffness,
        u: &[[f64; 3]; 2],
        ur: &[[f64; 3]; 2],
    ) -> ([[f64; 3]; 2], [[f64; 3]; 2], beam::SectionForces) {
        let planar: [[f64; 3]; 2] = std::array::from_fn(|i| [u[i][0], u[i][1], ur[i][2]]);
        let (f, s) = beam::b21_internal_force(self, stiffness, &planar);
        (
            std::array::from_fn(|i| [f[i][0], f[i][1], 0.0]),
            std::array::from_fn(|i| [0.0, 0.0, f[i][2]]),
            s,
        )
    }
    fn build(x: [[f64; 3]; 2], _n1: [f64; 3]) -> Result<Self, String> {
        beam::b21_geometry(&[[x[0][0], x[0][1]], [x[1][0], x[1][1]]])
    }
    fn lumped(&self, props: &section::SectionProperties, rho: f64) -> (f64, [[f64; 3]; 2]) {
        let m = beam::b21_lumped_mass(self, props, rho);
        (m[0][0], std::array::from_fn(|i| [0.0, 0.0, m[i][2]]))
    }
    fn stable_increment(
        &self,
        k: &beam::BeamStiffness,
        props: &section::SectionProperties,
        rho: f64,
    ) -> f64 {
        let m = beam::b21_lumped_mass(self, props, rho);
        beam::b21_stable_time_increment(self, k, &m)
    }
}

impl BeamKernel for beam::B31Geometry {
    const TYPE: ElementType = ElementType::B31;
    const DOFS: &'static [usize] = &[0, 1, 2, 3, 4, 5];
    fn length(&self) -> f64 {
        self.length
    }
    fn axis(&self) -> [f64; 3] {
        self.rotation[0]
    }
    #[inline]
    fn forces(
        &self,
        stiffness: &beam::BeamStiffness,
        u: &[[f64; 3]; 2],
        ur: &[[f64; 3]; 2],
    ) -> ([[f64; 3]; 2], [[f64; 3]; 2], beam::SectionForces) {
        let all: [[f64; 6]; 2] = std::array::from_fn(|i| {
            let (t, r) = (u[i], ur[i]);
            [t[0], t[1], t[2], r[0], r[1], r[2]]
        });
        let (f, s) = beam::b31_internal_force(self, stiffness, &all);
        (
            std::array::from_fn(|i| [f[i][0], f[i][1], f[i][2]]),
            std::array::from_fn(|i| [f[i][3], f[i][4], f[i][5]]),
            s,
        )
    }
    fn build(x: [[f64; 3]; 2], n1: [f64; 3]) -> Result<Self, String> {
        beam::b31_geometry(&x, n1)
    }
    fn lumped(&self, props: &section::SectionProperties, rho: f64) -> (f64, [[f64; 3]; 2]) {
        let m = beam::b31_lumped_mass(self, props, rho);
        (
            m[0][0],
            std::array::from_fn(|i| [m[i][3], m[i][4], m[i][5]]),
        )
    }
    fn stable_increment(
        &self,
        k: &beam::BeamStiffness,
        props: &section::SectionProperties,
        rho: f64,
    ) -> f64 {
        let m = beam::b31_lumped_mass(self, props, rho);
        beam::b31_stable_time_increment(self, k, &m)
    }
}

/// Total-form strain energy 0.5 (f.u + m.ur) of a linear beam.
#[inline]
fn beam_energy(f: &[[f64; 3]; 2], m: &[[f64; 3]; 2], u: &[[f64; 3]; 2], ur: &[[f64; 3]; 2]) -> f64 {
    0.5 * (0..2)
        .map(|i| {
            (0..3)
                .map(|d| f[i][d] * u[i][d] + m[i][d] * ur[i][d])
                .sum::<f64>()
        })
        .sum::<f64>()
}

/// The displacements the kernel sees for a pretension shortening `s`: node 2 moved by `s`
/// along the axis. That stretches the element by `s` and nothing else (no rotation, no
/// transverse motion), so the axial force grows by EA s / L and the offset-centroid moments
/// follow it, while the kernel stays the plain linear beam.
#[inline]
fn shortened(mut u: [[f64; 3]; 2], axis: [f64; 3], s: f64) -> [[f64; 3]; 2] {
    for d in 0..3 {
        u[1][d] += s * axis[d];
    }
    u
}

pub struct BeamBlock<G> {
    pub elements: Vec<usize>,
    pub conn: Vec<[u32; 2]>,
    pub section: Vec<u32>,
    pub geometry: Vec<G>,
    pub sections: Vec<BeamSection>,
    /// Density of each section's material.
    pub density: Vec<f64>,
}

impl<G> Default for BeamBlock<G> {
    fn default() -> Self {
        BeamBlock {
            elements: vec![],
            conn: vec![],
            section: vec![],
            geometry: vec![],
            sections: vec![],
            density: vec![],
        }
    }
}

impl<G: BeamKernel> BeamBlock<G> {
    /// Section forces of element `e` at displacements `u`, `ur` (with its shortening).
    pub fn section_forces(
        &self,
        e: usize,
        st: &BeamState,
        u: &[[f64; 3]],
        ur: &[[f64; 3]],
    ) -> beam::SectionForces {
        let sec = &self.sections[self.section[e] as usize];
        let g = &self.geometry[e];
        let u = shortened(gather(&self.conn[e], u), g.axis(), st.shortening);
        let (_, _, s) = g.forces(&sec.stiffness, &u, &gather(&self.conn[e], ur));
        s
    }

    /// The section-point stresses of element `e` at `at` (`S`/`MISES` are the integration
    /// point's; `MISESEND` the ends', see `element::beam::StressAt`).
    pub fn stress(
        &self,
        e: usize,
        st: &BeamState,
        u: &[[f64; 3]],
        ur: &[[f64; 3]],
        at: beam::StressAt,
    ) -> beam::BeamStress {
        let forces = self.section_forces(e, st, u, ur);
        beam::section_stress(
            &self.sections[self.section[e] as usize].properties,
            &forces,
            at,
        )
    }
}

impl<G: BeamKernel> ElementBlock for BeamBlock<G> {
    type State = BeamState;
    const NODES: usize = 2;
    const MOMENTS: bool = true;

    fn element_type(&self) -> ElementType {
        G::TYPE
    }
    fn elements(&self) -> &[usize] {
        &self.elements
    }
    fn nodes(&self, i: usize) -> &[u32] {
        &self.conn[i]
    }

    /// Linear beams in total form: the strain energy is 0.5 (f.u + m.ur), its change the
    /// increment (accumulated in `acc.strain`; the tensioning work in `acc.work`, added to
    /// the strain energy by `finish_chunk`).
    ///
    /// A bolt element under pretension holds its axial force exactly: the axial force is
    /// linear in the shortening with slope EA / L, so one step sets the shortening that gives
    /// the prescribed force at the current displacements (no control law to tune, no lag).
    /// Every element of a bolt in series carries that force, as in the static bolt.
    /// The energy the new shortening stores is work of the tensioning device (as for the
    /// SPRINGA bolt). Without a pretension the shortening stays frozen (ABAQUS `fixed`),
    /// and the bolt is elastic about it.
    fn update(
        &self,
        e: usize,
        input: &PassInput,
        st: &mut BeamState,
        forces: &mut [[f64; 3]],
        moments: &mut [[f64; 3]],
        acc: &mut ChunkResult,
    ) {
        let g = &self.geometry[e];
        let stiffness = &self.sections[self.section[e] as usize].stiffness;
        let ur = gather(&self.conn[e], input.ur);
        let u0 = gather(&self.conn[e], input.u);
        let mut u = shortened(u0, g.axis(), st.shortening);
        let (mut f, mut m, sf) = g.forces(stiffness, &u, &ur);
        let deformed = beam_energy(&f, &m, &u, &ur);
        acc.energy.strain += deformed - st.strain_energy;
        st.strain_energy = deformed;
        if st.pretension.is_finite() {
            st.shortening += (st.pretension - sf.axial) * g.length() / stiffness.ea;
            u = shortened(u0, g.axis(), st.shortening);
            (f, m, _) = g.forces(stiffness, &u, &ur);
            let tensioned = beam_energy(&f, &m, &u, &ur);
            acc.energy.work += tensioned - st.strain_energy;
            st.strain_energy = tensioned;
        }
        forces.copy_from_slice(&f);
        moments.copy_from_slice(&m);
    }

    fn finish_chunk(&self, mut acc: ChunkResult) -> ChunkResult {
        acc.energy.strain += acc.energy.work;
        acc
    }

    fn stable_increment(&self, i: usize, _st: &BeamState, _ctx: &DtContext) -> f64 {
        let si = self.section[i] as usize;
        let s = &self.sections[si];
        self.geometry[i].stable_increment(&s.stiffness, &s.properties, self.density[si])
    }

    fn stiffness(&self, e: usize, _ctx: &StiffnessContext) -> ElementStiffness {
        let k = &self.sections[self.section[e] as usize].stiffness;
        let g = &self.geometry[e];
        let comps = G::DOFS;
        let n = 2 * comps.len();
        let mut ke = vec![0.0; n * n];
        for j in 0..n {
            let mut u = [[0.0; 3]; 2];
            let mut ur = [[0.0; 3]; 2];
            let (node, c) = (j / comps.len(), comps[j % comps.len()]);
            if c < 3 {
                u[node][c] = 1.0;
            } else {
                ur[node][c - 3] = 1.0;
            }
            let (f, m, _) = g.forces(k, &u, &ur);
            for i in 0..n {
                let (ni, ci) = (i / comps.len(), comps[i % comps.len()]);
                ke[i * n + j] = if ci < 3 { f[ni][ci] } else { m[ni][ci - 3] };
            }
        }
        crate::engine::block::symmetrise(&mut ke, n);
        ElementStiffness {
            dofs: (0..n)
                .map(|i| 6 * self.conn[e][i / comps.len()] as usize + comps[i % comps.len()])
                .collect(),
            k: ke,
        }
    }

    fn values(&self, i: usize, st: &BeamState, input: &OutputInput) -> ElementValues {
        let forces = self.section_forces(i, st, input.u, input.ur);
        let sec = &self.sections[self.section[i] as usize];
        let s = beam::section_stress(&sec.properties, &forces, beam::StressAt::IntegrationPoint);
        ElementValues {
            stress: [s.s11_at_max, 0.0, 0.0, s.s12_at_max, 0.0, 0.0],
            mises: s.max_mises,
            peeq: 0.0,
            ..ElementValues::default()
        }
    }

    fn set_pretension(&self, st: &mut BeamState, force: f64) -> bool {
        st.pretension = force;
        true
    }
}

pub struct Builder<G> {
    block: BeamBlock<G>,
    /// Model property index -> section index.
    by_property: BTreeMap<usize, u32>,
}

impl<G> Default for Builder<G> {
    fn default() -> Self {
        Builder {
            block: BeamBlock::default(),
            by_property: BTreeMap::new(),
        }
    }
}

impl<G: BeamKernel> FamilyBuilder for Builder<G> {
    fn types(&self) -> &[ElementType] {
        std::slice::from_ref(&G::TYPE)
    }

    fn add(&mut self, e: usize, ctx: &mut BuildContext) -> Result<(), DeckError> {
        let el = &ctx.model.elements[e];
        let (
            Some(p),
            Some(Property::Beam {
                material,
                shape,
                n1,
            }),
        ) = (el.property, ctx.property(e).cloned())
        else {
            return Err(ctx.needs(e, "a *Beam Section"));
        };
        let mi = material;
        let rho = ctx.density(e, mi)?;
        let elastic = *ctx.laws[mi].elastic();
        let b = &mut self.block;
        let si = match self.by_property.get(&p) {
            Some(&s) => s,
            None => {
                let props = section::properties(&shape, elastic.poisson).map_err(|m| {
                    ctx.error(
                        &el.origin,
                        format!("beam section of element {}: {m}", ctx.model.element_name(e)),
                    )
                })?;
                let stiffness = beam::beam_stiffness(&props, elastic.young, elastic.shear);
                b.sections.push(BeamSection {
                    properties: props,
                    stiffness,
                    material: mi as u32,
                });
                b.density.push(rho);
                let s = b.sections.len() as u32 - 1;
                self.by_property.insert(p, s);
                s
            }
        };
        let props = &b.sections[si as usize].properties;
        let g = G::build(ctx.coordinates(e), n1).map_err(|m| ctx.element_error(e, m))?;
        let (m, inertia) = g.lumped(props, rho);
        let alpha = ctx.materials[mi].damping_alpha;
        let nodes = &el.nodes;
        ctx.lump.add(e, nodes, m, alpha);
        for (i, &n) in nodes.iter().enumerate() {
            for k in 0..3 {
                ctx.lump.inertia[n][k] += inertia[i][k];
            }
        }
        if ctx.in_rigid[e] {
            return Ok(()); // moves with its rigid body: mass only, no forces
        }
        b.elements.push(e);
        b.conn.push(ctx.connectivity(e));
        b.section.push(si);
        b.geometry.push(g);
        Ok(())
    }

    fn finish(self: Box<Self>) -> Option<Box<dyn Block>> {
        (!self.block.elements.is_empty()).then(|| Box::new(self.block) as Box<dyn Block>)
    }
}
