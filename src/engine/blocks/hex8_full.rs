//! C3D8: the fully integrated (selectively reduced, 2x2x2) hexahedron, no hourglass modes
//! (kernels in `element::hex8`).

use super::continuum::{self, PointState};
use super::{BuildContext, FamilyBuilder};
use crate::element::hex8::{self, Hex8FullGeometry};
use crate::element::hex8_full_pack::{
    self, Hex8FullElement, Hex8FullPack, Hex8FullRecord, PointParts,
};
use crate::element::lanes::PACK;
use crate::engine::block::{
    gather, update_each, Block, ChunkResult, DtContext, ElementBlock, ElementStiffness,
    ElementValues, KernelPath, OutputInput, PassInput, StiffnessContext,
};
use crate::engine::time_increment::StableIncrement;
use crate::error::DeckError;
use crate::model::ElementType;

/// The eight integration points of one element.
pub type HexFullState = [PointState; 8];

/// The engine's state as the packs read it (a newtype: `HexFullState` is a foreign array).
#[repr(transparent)]
struct Record(HexFullState);

impl Hex8FullRecord for Record {
    #[inline(always)]
    fn point(&mut self, g: usize) -> PointParts<'_> {
        let p = &mut self.0[g];
        PointParts {
            stress: &mut p.stress,
            plastic: &mut p.plastic,
            vol_rate: &mut p.vol_rate,
        }
    }
}

#[derive(Default)]
pub struct HexFullBlock {
    pub elements: Vec<usize>,
    pub conn: Vec<[u32; 8]>,
    pub material: Vec<u32>,
    pub geometry: Vec<Hex8FullGeometry>,
    pub dt_factor: Vec<f64>,
    /// The same elements in packs of eight, pack p = elements 8p .. 8p + 8.
    pub packs: Vec<Hex8FullPack>,
}

impl HexFullBlock {
    fn increment(
        &self,
        i: usize,
        x0: &[[f64; 3]],
        u: &[[f64; 3]],
        st: &HexFullState,
        bulk: (f64, f64),
        c: f64,
    ) -> f64 {
        let x: [[f64; 3]; 8] = std::array::from_fn(|k| {
            let n = self.conn[i][k] as usize;
            std::array::from_fn(|d| x0[n][d] + u[n][d])
        });
        let length = hex8::full_geometry(&x)
            .map(|g| g.char_length)
            .unwrap_or(0.0);
        continuum::wave_limit(length, c, self.dt_factor[i], 3.0, st[0].vol_rate, bulk)
    }
}

impl HexFullBlock {
    /// The in-pass stable increment of element `e` (state after its update).
    fn pass_increment(&self, e: usize, input: &PassInput, st: &HexFullState) -> StableIncrement {
        let c = input.materials[self.material[e] as usize].wave_speed_3d;
        StableIncrement {
            dt: input.scaled(
                self.elements[e],
                self.increment(e, input.x0, input.u, st, input.bulk_viscosity, c),
            ),
            element: Some(self.elements[e]),
        }
    }
}

impl ElementBlock for HexFullBlock {
    type State = HexFullState;
    const NODES: usize = 8;

    fn element_type(&self) -> ElementType {
        ElementType::C3D8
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
        st: &mut HexFullState,
        forces: &mut [[f64; 3]],
        _moments: &mut [[f64; 3]],
        acc: &mut ChunkResult,
    ) {
        let g = &self.geometry[e];
        let mi = self.material[e] as usize;
        let du = gather(&self.conn[e], input.du);
        let des = hex8::full_strain_increments(g, &du);
        let mut stresses = [[0.0; 6]; 8];
        for q in 0..8 {
            let (s, inc) = continuum::update_point_3d(
                &input.laws[mi],
                &input.materials[mi],
                &mut st[q],
                &des[q],
                g.char_length,
                input,
            );
            stresses[q] = s;
            acc.energy += continuum::scale(inc, g.weight_volume[q]);
        }
        forces.copy_from_slice(&hex8::full_stress_force(g, &stresses));
        if input.stable_increment {
            acc.dt = acc.dt.min(self.pass_increment(e, input, st));
        }
    }

    /// Packs of eight from the first element of the chunk (see `HexBlock::update_chunk`).
    fn update_chunk(
        &self,
        first: usize,
        input: &PassInput,
        path: KernelPath,
        states: &mut [HexFullState],
        forces: &mut [[f64; 3]],
        moments: &mut [[f64; 3]],
        acc: &mut ChunkResult,
    ) {
        let KernelPath::Packs(backend) = path else {
            return update_each(self, first, input, states, forces, moments, acc);
        };
        debug_assert_eq!(first % PACK, 0);
        let n = states.len();
        let packs = &self.packs[first / PACK..(first + n).div_ceil(PACK)];
        // SAFETY: `Record` is `repr(transparent)` over `HexFullState`.
        let records: &mut [Record] =
            unsafe { std::slice::from_raw_parts_mut(states.as_mut_ptr().cast(), n) };
        continuum::with_pack_energy(acc, |sum| {
            hex8_full_pack::update_chunk_records(
                backend,
                packs,
                records,
                &self.conn[first..first + n],
                input.du,
                &continuum::pack_step(input),
                input.laws,
                forces,
                sum,
            )
        });
        if input.stable_increment {
            for (k, st) in states.iter().enumerate() {
                acc.dt = acc.dt.min(self.pass_increment(first + k, input, st));
            }
        }
    }

    fn stable_increment(&self, i: usize, st: &HexFullState, ctx: &DtContext) -> f64 {
        let c = ctx.materials[self.material[i] as usize].wave_speed_3d;
        self.increment(i, ctx.x0, ctx.u, st, ctx.bulk_viscosity, c)
    }

    fn deforms_increment(&self) -> bool {
        true
    }

    fn stiffness(&self, e: usize, ctx: &StiffnessContext) -> ElementStiffness {
        let g = &self.geometry[e];
        let el = *ctx.laws[self.material[e] as usize].elastic();
        let mut k = vec![0.0; 24 * 24];
        for j in 0..24 {
            let mut du = [[0.0; 3]; 8];
            du[j / 3][j % 3] = 1.0;
            let de = hex8::full_strain_increments(g, &du);
            let s: [[f64; 6]; 8] = std::array::from_fn(|q| {
                let mut s = [0.0; 6];
                el.update_3d(&mut s, &de[q]);
                s
            });
            for (i, f) in hex8::full_stress_force(g, &s)
                .as_flattened()
                .iter()
                .enumerate()
            {
                k[i * 24 + j] = *f;
            }
        }
        crate::engine::block::symmetrise(&mut k, 24);
        ElementStiffness {
            dofs: (0..24)
                .map(|i| 6 * self.conn[e][i / 3] as usize + i % 3)
                .collect(),
            k,
        }
    }

    fn values(&self, i: usize, pts: &HexFullState, input: &OutputInput) -> ElementValues {
        let mut v = ElementValues {
            strain: [0.0; 6],
            plastic_strain: [0.0; 6],
            ..ElementValues::default()
        };
        // Strains: the mean over the points as the stress, each point's E = B-bar u.
        let e = hex8::full_strain_increments(&self.geometry[i], &gather(&self.conn[i], input.u));
        let law = &input.laws[self.material[i] as usize];
        for (p, e) in pts.iter().zip(e) {
            let (strain, plastic) = continuum::strains_3d(law, e, &p.stress);
            for k in 0..6 {
                v.stress[k] += p.stress[k] / 8.0;
                v.strain[k] += strain[k] / 8.0;
                v.plastic_strain[k] += plastic[k] / 8.0;
            }
            // Mises and PEEQ: the largest over the integration points.
            v.mises = v.mises.max(crate::material::mises(&p.stress));
            v.peeq = v.peeq.max(p.plastic.peeq);
        }
        v
    }
}

#[derive(Default)]
pub struct Builder {
    block: HexFullBlock,
}

impl FamilyBuilder for Builder {
    fn types(&self) -> &[ElementType] {
        &[ElementType::C3D8]
    }

    fn add(&mut self, e: usize, ctx: &mut BuildContext) -> Result<(), DeckError> {
        let (mi, _) = ctx.solid(e)?;
        let rho = ctx.density(e, mi)?;
        let g = hex8::full_geometry(&ctx.coordinates(e)).map_err(|m| ctx.element_error(e, m))?;
        let mat = ctx.materials[mi];
        let nodes = &ctx.model.elements[e].nodes;
        ctx.lump.add(
            e,
            nodes,
            hex8::lumped_mass(g.volume, rho),
            mat.damping_alpha,
        );
        if ctx.in_rigid[e] {
            return Ok(()); // moves with its rigid body: mass only, no forces
        }
        let elastic = *ctx.laws[mi].elastic();
        // The selectively reduced element's highest mode, estimated by the uniform-strain
        // element on its mean gradients (no hourglass modes).
        let w =
            continuum::hex_max_frequency_uniform(&g.mean_grad, elastic.lambda, elastic.shear, rho);
        let b = &mut self.block;
        b.elements.push(e);
        b.conn.push(ctx.connectivity(e));
        b.material.push(mi as u32);
        b.dt_factor
            .push(2.0 * mat.wave_speed_3d / (w * g.char_length));
        if b.packs.last().is_none_or(|p| p.live() == PACK) {
            b.packs.push(Hex8FullPack::default());
        }
        let element = Hex8FullElement {
            geometry: &g,
            material: mi as u32,
            density: mat.density,
            wave_speed: mat.wave_speed_3d,
        };
        b.packs.last_mut().unwrap().push(&element, ctx.laws);
        b.geometry.push(g);
        Ok(())
    }

    fn finish(self: Box<Self>) -> Option<Box<dyn Block>> {
        (!self.block.elements.is_empty()).then(|| Box::new(self.block) as Box<dyn Block>)
    }
}
