//! Element blocks: all elements of one type in contiguous arrays, and the parallel loop
//! that turns the displacement increment into internal forces.
//!
//! Every element writes its nodal forces into its own slots of a force slab (no two
//! elements share a slot), in parallel; the solver then gathers the slab into nodal forces
//! in a fixed order. Energies are summed per fixed-size chunk and the chunk sums added in
//! order. So results are bit-identical for any number of threads.

use super::bulk_viscosity;
use super::energy::EnergyIncrement;
use crate::element::{beam, connector, hex8, quad4, section};
use crate::material::{Law, PlasticState};
use rayon::prelude::*;

/// Elements per parallel work item; fixed so that energy sums do not depend on threads.
pub const CHUNK: usize = 256;

/// Material constants the element loop needs besides the law itself.
#[derive(Clone, Copy, Debug)]
pub struct MaterialConstants {
    pub density: f64,
    /// Dilatational wave speed (3D) or plane-stress wave speed (CPS).
    pub wave_speed_3d: f64,
    pub wave_speed_plane: f64,
    pub damping_alpha: f64,
}

/// Per-increment inputs shared by all blocks.
pub struct IncrementInput<'a> {
    /// Displacement increment u^{n+1} - u^n, translations.
    pub du: &'a [[f64; 3]],
    /// Rotation increment (small rotations add), for beams.
    pub dur: &'a [[f64; 3]],
    /// Total displacement and rotation at n+1 (linear beams and springs are total-form).
    pub u: &'a [[f64; 3]],
    pub ur: &'a [[f64; 3]],
    /// Half-step velocity v^{n+1/2} (dashpots).
    pub v: &'a [[f64; 3]],
    /// Reference coordinates.
    pub x0: &'a [[f64; 3]],
    pub dt: f64,
    pub bulk_viscosity: (f64, f64),
    pub laws: &'a [Law],
    pub materials: &'a [MaterialConstants],
}

/// State of a one-point continuum element.
#[derive(Clone, Copy, Debug, Default)]
pub struct PointState {
    pub stress: [f64; 6],
    pub plastic: PlasticState,
    /// Last volumetric strain rate (for the bulk-viscosity term of the stable increment).
    pub vol_rate: f64,
}

#[derive(Clone, Copy, Debug, Default)]
pub struct HexState {
    pub point: PointState,
    /// Hourglass generalized displacements q (4 modes x 3 directions).
    pub hourglass: [[f64; 3]; 4],
}

#[derive(Default)]
pub struct HexBlock {
    /// Model element index of each element.
    pub elements: Vec<usize>,
    pub conn: Vec<[u32; 8]>,
    pub material: Vec<u32>,
    pub geometry: Vec<hex8::Hex8Geometry>,
    /// Stable increment of the element over L / c_d: 2 c_d / (omega_max L) from its exact
    /// highest frequency (below 1: a free cube breathes at 1.36 x 2 c_d / L).
    pub dt_factor: Vec<f64>,
    pub hourglass_stiffness: Vec<f64>,
    pub state: Vec<HexState>,
    pub energy: Vec<EnergyIncrement>,
}

#[derive(Default)]
pub struct HexFullBlock {
    pub elements: Vec<usize>,
    pub conn: Vec<[u32; 8]>,
    pub material: Vec<u32>,
    pub geometry: Vec<hex8::Hex8FullGeometry>,
    pub dt_factor: Vec<f64>,
    pub state: Vec<[PointState; 8]>,
    pub energy: Vec<EnergyIncrement>,
}

#[derive(Clone, Copy, Debug, Default)]
pub struct QuadState {
    pub point: PointState,
    pub hourglass: [f64; 2],
}

#[derive(Default)]
pub struct QuadBlock {
    pub elements: Vec<usize>,
    pub conn: Vec<[u32; 4]>,
    pub material: Vec<u32>,
    pub thickness: Vec<f64>,
    pub geometry: Vec<quad4::Quad4Geometry>,
    pub dt_factor: Vec<f64>,
    pub hourglass_stiffness: Vec<f64>,
    pub state: Vec<QuadState>,
    pub energy: Vec<EnergyIncrement>,
}

pub struct BeamBlock<G> {
    pub elements: Vec<usize>,
    pub conn: Vec<[u32; 2]>,
    pub section: Vec<u32>,
    pub geometry: Vec<G>,
    /// Current strain energy of each element (linear, total form: 0.5 f.u).
    pub strain_energy: Vec<f64>,
    /// Bolt pretension: the axial force held in this step (NaN: none, the shortening stays
    /// as it is), and the pretension shortening, a stress-free shortening of the element
    /// (m) that the tensioning device put in (ABAQUS's pre-tension section adjustment).
    pub pretension: Vec<f64>,
    pub shortening: Vec<f64>,
    pub energy: Vec<EnergyIncrement>,
}

impl<G> Default for BeamBlock<G> {
    fn default() -> Self {
        BeamBlock {
            elements: vec![],
            conn: vec![],
            section: vec![],
            geometry: vec![],
            strain_energy: vec![],
            pretension: vec![],
            shortening: vec![],
            energy: vec![],
        }
    }
}

/// A beam section with the stiffness it gives with its material.
pub struct BeamSection {
    pub properties: section::SectionProperties,
    pub stiffness: beam::BeamStiffness,
    pub material: u32,
}

#[derive(Default)]
pub struct SpringBlock {
    pub elements: Vec<usize>,
    pub conn: Vec<[u32; 2]>,
    /// Free length; a pretensioned bolt shortens it.
    pub length0: Vec<f64>,
    /// Bolt pretension force held in this step (NaN: none, the length stays as it is).
    pub pretension: Vec<f64>,
    pub stiffness: Vec<f64>,
    /// Current axial force (tension positive) and stored energy.
    pub force: Vec<f64>,
    pub strain_energy: Vec<f64>,
    pub energy: Vec<EnergyIncrement>,
}

#[derive(Default)]
pub struct DashpotBlock {
    pub elements: Vec<usize>,
    pub conn: Vec<[u32; 2]>,
    pub coefficient: Vec<f64>,
    pub force: Vec<f64>,
    pub energy: Vec<EnergyIncrement>,
}

#[inline]
fn gather<const N: usize>(conn: &[u32; N], a: &[[f64; 3]]) -> [[f64; 3]; N] {
    std::array::from_fn(|i| a[conn[i] as usize])
}

#[inline]
fn dot6(a: &[f64; 6], b: &[f64; 6]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2] + a[3] * b[3] + a[4] * b[4] + a[5] * b[5]
}

/// Stress update of one continuum point with bulk viscosity: returns the stress for the
/// nodal forces (material + viscous) and the energy increment per unit volume.
#[inline(always)]
fn update_point_3d(
    law: &Law,
    mat: &MaterialConstants,
    p: &mut PointState,
    de: &[f64; 6],
    length: f64,
    input: &IncrementInput,
) -> ([f64; 6], EnergyIncrement) {
    let old = p.stress;
    let plastic = law.update_3d(&mut p.stress, &mut p.plastic, de);
    let dvol = de[0] + de[1] + de[2];
    p.vol_rate = dvol / input.dt;
    let sv = bulk_viscosity::viscous_stress(
        input.bulk_viscosity,
        mat.density,
        mat.wave_speed_3d,
        length,
        p.vol_rate,
    );
    let mid: [f64; 6] = std::array::from_fn(|k| 0.5 * (old[k] + p.stress[k]));
    let mut s = p.stress;
    s[0] += sv;
    s[1] += sv;
    s[2] += sv;
    let e = EnergyIncrement {
        strain: dot6(&mid, de) - plastic,
        plastic,
        hourglass: 0.0,
        viscous: sv * dvol,
        friction: 0.0,
        work: 0.0,
    };
    (s, e)
}

fn scale(e: EnergyIncrement, v: f64) -> EnergyIncrement {
    EnergyIncrement {
        strain: e.strain * v,
        plastic: e.plastic * v,
        hourglass: e.hourglass * v,
        viscous: e.viscous * v,
        friction: e.friction * v,
        work: e.work * v,
    }
}

fn sum_energy(e: &[EnergyIncrement]) -> EnergyIncrement {
    let mut total = EnergyIncrement::default();
    for x in e {
        total += *x;
    }
    total
}

impl HexBlock {
    pub fn len(&self) -> usize {
        self.elements.len()
    }

    pub fn is_empty(&self) -> bool {
        self.elements.is_empty()
    }

    /// Internal forces at n+1 into `slab` (8 slots per element); returns the energy increment.
    pub fn internal_force(
        &mut self,
        input: &IncrementInput,
        slab: &mut [[f64; 3]],
    ) -> EnergyIncrement {
        let chunks = self.energy.len();
        (
            self.state.par_chunks_mut(CHUNK),
            slab.par_chunks_mut(8 * CHUNK),
            self.energy.par_iter_mut(),
        )
            .into_par_iter()
            .enumerate()
            .for_each(|(c, (states, forces, energy))| {
                let mut sum = EnergyIncrement::default();
                let first = c * CHUNK;
                for (k, st) in states.iter_mut().enumerate() {
                    let e = first + k;
                    let conn = &self.conn[e];
                    let g = &self.geometry[e];
                    let mi = self.material[e] as usize;
                    let du = gather(conn, input.du);
                    let de = hex8::strain_increment(g, &du);
                    let (s, inc) = update_point_3d(
                        &input.laws[mi],
                        &input.materials[mi],
                        &mut st.point,
                        &de,
                        g.char_length,
                        input,
                    );
                    let mut f = hex8::stress_force(g, &s);
                    let dq = hex8::hourglass_increment(g, &du);
                    let k_hg = self.hourglass_stiffness[e];
                    let mut w_hg = 0.0;
                    for a in 0..4 {
                        for d in 0..3 {
                            w_hg += (st.hourglass[a][d] + 0.5 * dq[a][d]) * dq[a][d];
                            st.hourglass[a][d] += dq[a][d];
                        }
                    }
                    let fh = hex8::hourglass_force(g, &st.hourglass, k_hg);
                    for a in 0..8 {
                        for d in 0..3 {
                            f[a][d] += fh[a][d];
                        }
                    }
                    forces[8 * k..8 * k + 8].copy_from_slice(&f);
                    let mut inc = scale(inc, g.volume);
                    inc.hourglass = k_hg * w_hg;
                    sum += inc;
                }
                *energy = sum;
            });
        debug_assert_eq!(chunks, self.energy.len());
        sum_energy(&self.energy)
    }
}

impl HexFullBlock {
    pub fn internal_force(
        &mut self,
        input: &IncrementInput,
        slab: &mut [[f64; 3]],
    ) -> EnergyIncrement {
        (
            self.state.par_chunks_mut(CHUNK),
            slab.par_chunks_mut(8 * CHUNK),
            self.energy.par_iter_mut(),
        )
            .into_par_iter()
            .enumerate()
            .for_each(|(c, (states, forces, energy))| {
                let mut sum = EnergyIncrement::default();
                for (k, st) in states.iter_mut().enumerate() {
                    let e = c * CHUNK + k;
                    let g = &self.geometry[e];
                    let mi = self.material[e] as usize;
                    let du = gather(&self.conn[e], input.du);
                    let des = hex8::full_strain_increments(g, &du);
                    let mut stresses = [[0.0; 6]; 8];
                    for q in 0..8 {
                        let (s, inc) = update_point_3d(
                            &input.laws[mi],
                            &input.materials[mi],
                            &mut st[q],
                            &des[q],
                            g.char_length,
                            input,
                        );
                        stresses[q] = s;
                        sum += scale(inc, g.weight_volume[q]);
                    }
                    let f = hex8::full_stress_force(g, &stresses);
                    forces[8 * k..8 * k + 8].copy_from_slice(&f);
                }
                *energy = sum;
            });
        sum_energy(&self.energy)
    }
}

impl QuadBlock {
    pub fn internal_force(
        &mut self,
        input: &IncrementInput,
        slab: &mut [[f64; 3]],
    ) -> EnergyIncrement {
        (
            self.state.par_chunks_mut(CHUNK),
            slab.par_chunks_mut(4 * CHUNK),
            self.energy.par_iter_mut(),
        )
            .into_par_iter()
            .enumerate()
            .for_each(|(c, (states, forces, energy))| {
                let mut sum = EnergyIncrement::default();
                for (k, st) in states.iter_mut().enumerate() {
                    let e = c * CHUNK + k;
                    let g = &self.geometry[e];
                    let mi = self.material[e] as usize;
                    let mat = &input.materials[mi];
                    let conn = &self.conn[e];
                    let du: [[f64; 2]; 4] = std::array::from_fn(|i| {
                        let d = input.du[conn[i] as usize];
                        [d[0], d[1]]
                    });
                    let de = quad4::strain_increment(g, &du);
                    let old = st.point.stress;
                    let (plastic, de33) = input.laws[mi].update_plane_stress(
                        &mut st.point.stress,
                        &mut st.point.plastic,
                        &de,
                    );
                    let dvol = de[0] + de[1] + de33;
                    st.point.vol_rate = dvol / input.dt;
                    let sv = bulk_viscosity::viscous_stress(
                        input.bulk_viscosity,
                        mat.density,
                        mat.wave_speed_plane,
                        g.char_length,
                        st.point.vol_rate,
                    );
                    // In plane stress the viscous pressure acts in the plane only.
                    let mut s = st.point.stress;
                    s[0] += sv;
                    s[1] += sv;
                    let t = self.thickness[e];
                    let mut f = quad4::stress_force(g, &s, t);
                    let dq = quad4::hourglass_increment(g, &du);
                    let k_hg = self.hourglass_stiffness[e];
                    let w_hg = (st.hourglass[0] + 0.5 * dq[0]) * dq[0]
                        + (st.hourglass[1] + 0.5 * dq[1]) * dq[1];
                    st.hourglass[0] += dq[0];
                    st.hourglass[1] += dq[1];
                    let fh = quad4::hourglass_force(g, &st.hourglass, k_hg);
                    for a in 0..4 {
                        f[a][0] += fh[a][0];
                        f[a][1] += fh[a][1];
                        forces[4 * k + a] = [f[a][0], f[a][1], 0.0];
                    }
                    let s_mid = [
                        0.5 * (old[0] + st.point.stress[0]),
                        0.5 * (old[1] + st.point.stress[1]),
                        0.5 * (old[3] + st.point.stress[3]),
                    ];
                    let vol = g.area * t;
                    sum += EnergyIncrement {
                        strain: vol
                            * (s_mid[0] * de[0] + s_mid[1] * de[1] + s_mid[2] * de[2] - plastic),
                        plastic: vol * plastic,
                        hourglass: k_hg * w_hg,
                        viscous: vol * sv * (de[0] + de[1]),
                        friction: 0.0,
                        work: 0.0,
                    };
                }
                *energy = sum;
            });
        sum_energy(&self.energy)
    }
}

/// A beam family as the block loop sees it: nodal translations and rotations (global
/// frame) in, nodal forces and moments and the section forces out. B21 uses the in-plane
/// part (u1, u2, ur3) and returns zero out-of-plane components.
pub trait BeamKernel: Sync {
    /// Element length and unit axis (node 1 to node 2, global frame).
    fn length(&self) -> f64;
    fn axis(&self) -> [f64; 3];
    fn forces(
        &self,
        stiffness: &beam::BeamStiffness,
        u: &[[f64; 3]; 2],
        ur: &[[f64; 3]; 2],
    ) -> ([[f64; 3]; 2], [[f64; 3]; 2], beam::SectionForces);
}

impl BeamKernel for beam::B21Geometry {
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
}

impl BeamKernel for beam::B31Geometry {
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

impl<G: BeamKernel> BeamBlock<G> {
    /// Forces (slab) and moments (moment slab), 2 slots per element each. Linear beams
    /// in total form: the strain energy is 0.5 (f.u + m.ur), its change the increment.
    ///
    /// A bolt element under pretension holds its axial force exactly: the axial force is
    /// linear in the shortening with slope EA / L, so one step sets the shortening that gives
    /// the prescribed force at the current displacements (no control law to tune, no lag).
    /// Every element of a bolt in series carries that force, as in the static bolt.
    /// The energy the new shortening stores is work of the tensioning device (as for the
    /// SPRINGA bolt). Without a pretension the shortening stays frozen (ABAQUS `fixed`),
    /// and the bolt is elastic about it.
    pub fn internal_force(
        &mut self,
        input: &IncrementInput,
        sections: &[BeamSection],
        slab: &mut [[f64; 3]],
        mslab: &mut [[f64; 3]],
    ) -> EnergyIncrement {
        let (conn, geometry, section, pretension) =
            (&self.conn, &self.geometry, &self.section, &self.pretension);
        (
            self.strain_energy.par_chunks_mut(CHUNK),
            self.shortening.par_chunks_mut(CHUNK),
            slab.par_chunks_mut(2 * CHUNK),
            mslab.par_chunks_mut(2 * CHUNK),
            self.energy.par_iter_mut(),
        )
            .into_par_iter()
            .enumerate()
            .for_each(|(c, (se, shortening, forces, moments, energy))| {
                let (mut strain, mut work) = (0.0, 0.0);
                for (k, w) in se.iter_mut().enumerate() {
                    let e = c * CHUNK + k;
                    let g = &geometry[e];
                    let stiffness = &sections[section[e] as usize].stiffness;
                    let ur = gather(&conn[e], input.ur);
                    let u0 = gather(&conn[e], input.u);
                    let mut u = shortened(u0, g.axis(), shortening[k]);
                    let (mut f, mut m, sf) = g.forces(stiffness, &u, &ur);
                    let deformed = beam_energy(&f, &m, &u, &ur);
                    strain += deformed - *w;
                    *w = deformed;
                    if pretension[e].is_finite() {
                        shortening[k] += (pretension[e] - sf.axial) * g.length() / stiffness.ea;
                        u = shortened(u0, g.axis(), shortening[k]);
                        (f, m, _) = g.forces(stiffness, &u, &ur);
                        let tensioned = beam_energy(&f, &m, &u, &ur);
                        work += tensioned - *w;
                        *w = tensioned;
                    }
                    forces[2 * k..2 * k + 2].copy_from_slice(&f);
                    moments[2 * k..2 * k + 2].copy_from_slice(&m);
                }
                *energy = EnergyIncrement {
                    strain: strain + work,
                    work,
                    ..Default::default()
                };
            });
        sum_energy(&self.energy)
    }

    /// Section forces of element `e` at the current displacements (for output).
    pub fn section_forces(
        &self,
        e: usize,
        sections: &[BeamSection],
        u: &[[f64; 3]],
        ur: &[[f64; 3]],
    ) -> beam::SectionForces {
        let sec = &sections[self.section[e] as usize];
        let g = &self.geometry[e];
        let u = shortened(gather(&self.conn[e], u), g.axis(), self.shortening[e]);
        let (_, _, s) = g.forces(&sec.stiffness, &u, &gather(&self.conn[e], ur));
        s
    }
}

impl super::Blocks {
    /// Release every bolt pretension (a step starts without any; its `*Bolt Load`s then
    /// set theirs): bolts keep the length they reached.
    pub fn release_bolts(&mut self) {
        if let Some(b) = self.springs.as_mut() {
            b.pretension.fill(f64::NAN);
        }
        if let Some(b) = self.b21.as_mut() {
            b.pretension.fill(f64::NAN);
        }
        if let Some(b) = self.b31.as_mut() {
            b.pretension.fill(f64::NAN);
        }
    }

    /// Hold the axial force of the bolt element in `slot` at `force` (N, tension positive;
    /// NaN: release it, keeping its length). Elements that cannot be bolts are ignored
    /// (the deck reader and `prepare` refuse them).
    pub fn set_bolt_force(&mut self, slot: super::prepare::Slot, force: f64) {
        use super::prepare::Slot;
        match slot {
            Slot::Spring(i) => {
                if let Some(b) = self.springs.as_mut() {
                    b.pretension[i as usize] = force;
                }
            }
            Slot::B21(i) => {
                if let Some(b) = self.b21.as_mut() {
                    b.pretension[i as usize] = force;
                }
            }
            Slot::B31(i) => {
                if let Some(b) = self.b31.as_mut() {
                    b.pretension[i as usize] = force;
                }
            }
            _ => {}
        }
    }
}

impl SpringBlock {
    pub fn internal_force(
        &mut self,
        input: &IncrementInput,
        slab: &mut [[f64; 3]],
    ) -> EnergyIncrement {
        let (conn, stiffness, pretension) = (&self.conn, &self.stiffness, &self.pretension);
        (
            self.strain_energy.par_chunks_mut(CHUNK),
            self.force.par_chunks_mut(CHUNK),
            self.length0.par_chunks_mut(CHUNK),
            slab.par_chunks_mut(2 * CHUNK),
            self.energy.par_iter_mut(),
        )
            .into_par_iter()
            .enumerate()
            .for_each(|(c, (se, axial, length0, forces, energy))| {
                let (mut strain, mut work) = (0.0, 0.0);
                for k in 0..se.len() {
                    let e = c * CHUNK + k;
                    let x: [[f64; 3]; 2] = std::array::from_fn(|i| {
                        let n = conn[e][i] as usize;
                        std::array::from_fn(|d| input.x0[n][d] + input.u[n][d])
                    });
                    let (_, w_old) = connector::springa_force(&x, length0[k], stiffness[e]);
                    strain += w_old - se[k];
                    // A pretensioned bolt: the free length follows the bolt so that its
                    // force is the pretension; the energy that shortening puts in is work
                    // of the tensioning device.
                    if pretension[e].is_finite() {
                        length0[k] = distance(&x) - pretension[e] / stiffness[e];
                    }
                    // f2 is the force the spring exerts on node 2; the internal force
                    // (what the node must supply) is its opposite.
                    let (f2, w) = connector::springa_force(&x, length0[k], stiffness[e]);
                    work += w - w_old;
                    forces[2 * k] = f2;
                    forces[2 * k + 1] = [-f2[0], -f2[1], -f2[2]];
                    axial[k] = tension(&x, f2);
                    se[k] = w;
                }
                *energy = EnergyIncrement {
                    strain: strain + work,
                    work,
                    ..Default::default()
                };
            });
        sum_energy(&self.energy)
    }
}

fn distance(x: &[[f64; 3]; 2]) -> f64 {
    let d: [f64; 3] = std::array::from_fn(|k| x[1][k] - x[0][k]);
    (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt()
}

/// Axial force, tension positive, from the force `f2` a connector exerts on its node 2
/// (a stretched connector pulls node 2 back toward node 1).
fn tension(x: &[[f64; 3]; 2], f2: [f64; 3]) -> f64 {
    let d: [f64; 3] = std::array::from_fn(|k| x[1][k] - x[0][k]);
    let l = (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt();
    if l > 0.0 {
        -(d[0] * f2[0] + d[1] * f2[1] + d[2] * f2[2]) / l
    } else {
        0.0
    }
}

impl DashpotBlock {
    pub fn internal_force(
        &mut self,
        input: &IncrementInput,
        slab: &mut [[f64; 3]],
    ) -> EnergyIncrement {
        (
            self.force.par_chunks_mut(CHUNK),
            slab.par_chunks_mut(2 * CHUNK),
            self.energy.par_iter_mut(),
        )
            .into_par_iter()
            .enumerate()
            .for_each(|(c, (axial, forces, energy))| {
                let mut sum = 0.0;
                for k in 0..axial.len() {
                    let e = c * CHUNK + k;
                    let conn = &self.conn[e];
                    let x: [[f64; 3]; 2] = std::array::from_fn(|i| {
                        let n = conn[i] as usize;
                        std::array::from_fn(|d| input.x0[n][d] + input.u[n][d])
                    });
                    let v: [[f64; 3]; 2] = std::array::from_fn(|i| input.v[conn[i] as usize]);
                    let (f2, power) = connector::dashpota_force(&x, &v, self.coefficient[e]);
                    forces[2 * k] = f2;
                    forces[2 * k + 1] = [-f2[0], -f2[1], -f2[2]];
                    axial[k] = tension(&x, f2);
                    sum += power * input.dt;
                }
                *energy = EnergyIncrement {
                    viscous: sum,
                    ..Default::default()
                };
            });
        sum_energy(&self.energy)
    }
}
