//! C3D8R: the one-point hexahedron with Flanagan-Belytschko stiffness hourglass control
//! (kernels in `element::hex8`).

use super::continuum::{self, PointState};
use super::{hourglass_scale, BuildContext, FamilyBuilder};
use crate::element::hex8::{self, Hex8Geometry};
use crate::element::hex8_pack::{self, Hex8Element, Hex8Pack, Hex8Parts, Hex8Record};
use crate::element::lanes::PACK;
use crate::engine::block::{
    gather, update_each, Block, ChunkResult, DtContext, ElementBlock, ElementStiffness,
    ElementValues, KernelPath, OutputInput, PassInput, StiffnessContext,
};
use crate::engine::time_increment::StableIncrement;
use crate::error::DeckError;
use crate::model::ElementType;
use bytemuck::{Pod, Zeroable};

#[repr(C)]
#[derive(Clone, Copy, Debug, Default, Pod, Zeroable)]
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
    pub geometry: Vec<Hex8Geometry>,
    /// Stable increment of the element over L / c_d: 2 c_d / (omega_max L) from its exact
    /// highest frequency (below 1: a free cube breathes at 1.36 x 2 c_d / L).
    pub dt_factor: Vec<f64>,
    pub hourglass_stiffness: Vec<f64>,
    /// The same elements in packs of eight (struct of arrays, material constants included),
    /// pack p = elements 8p .. 8p + 8: the vector path of `update_chunk`.
    pub packs: Vec<Hex8Pack>,
}

impl Hex8Record for HexState {
    #[inline(always)]
    fn parts(&mut self) -> Hex8Parts<'_> {
        Hex8Parts {
            stress: &mut self.point.stress,
            plastic: &mut self.point.plastic,
            vol_rate: &mut self.point.vol_rate,
            hourglass: &mut self.hourglass,
        }
    }
}

impl HexBlock {
    /// The in-pass stable increment of element `e` (state after its update).
    fn pass_increment(&self, e: usize, input: &PassInput, st: &HexState) -> StableIncrement {
        let c = input.materials[self.material[e] as usize].wave_speed_3d;
        let length = self.current_length(e, input.x0, input.u);
        StableIncrement {
            dt: input.scaled(
                self.elements[e],
                self.limit(e, length, st, input.bulk_viscosity, c),
            ),
            element: Some(self.elements[e]),
        }
    }

    /// The element's stable increment with characteristic length `length`.
    fn limit(&self, i: usize, length: f64, state: &HexState, input: (f64, f64), c: f64) -> f64 {
        continuum::wave_limit(
            length,
            c,
            self.dt_factor[i],
            3.0,
            state.point.vol_rate,
            input,
        )
    }

    fn current_length(&self, i: usize, x0: &[[f64; 3]], u: &[[f64; 3]]) -> f64 {
        let x: [[f64; 3]; 8] = std::array::from_fn(|k| {
            let n = self.conn[i][k] as usize;
            std::array::from_fn(|d| x0[n][d] + u[n][d])
        });
        hex8::geometry(&x).map(|g| g.char_length).unwrap_or(0.0)
    }
}

impl ElementBlock for HexBlock {
    type State = HexState;
    const NODES: usize = 8;

    fn element_type(&self) -> ElementType {
        ElementType::C3D8R
    }
    fn elements(&self) -> &[usize] {
        &self.elements
    }
    fn nodes(&self, i: usize) -> &[u32] {
        &self.conn[i]
    }

    #[inline]
    fn update(
        &self,
        e: usize,
        input: &PassInput,
        st: &mut HexState,
        forces: &mut [[f64; 3]],
        _moments: &mut [[f64; 3]],
        acc: &mut ChunkResult,
    ) {
        let conn = &self.conn[e];
        let g = &self.geometry[e];
        let mi = self.material[e] as usize;
        let du = gather(conn, input.du);
        let de = hex8::strain_increment(g, &du);
        let (s, inc) = continuum::update_point_3d(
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
        forces.copy_from_slice(&f);
        let mut inc = continuum::scale(inc, g.volume);
        inc.hourglass = k_hg * w_hg;
        acc.energy += inc;
        if input.stable_increment {
            acc.dt = acc.dt.min(self.pass_increment(e, input, st));
        }
    }

    /// Packs of eight from the first element of the chunk (a multiple of 8); each element's
    /// operations are those of `update` in its order, so the bits are the same.
    fn update_chunk(
        &self,
        first: usize,
        input: &PassInput,
        path: KernelPath,
        states: &mut [HexState],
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
        continuum::with_pack_energy(acc, |sum| {
            hex8_pack::update_chunk_records(
                backend,
                packs,
                states,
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

    fn stable_increment(&self, i: usize, state: &HexState, ctx: &DtContext) -> f64 {
        let c = ctx.materials[self.material[i] as usize].wave_speed_3d;
        let length = self.current_length(i, ctx.x0, ctx.u);
        self.limit(i, length, state, ctx.bulk_viscosity, c)
    }

    fn deforms_increment(&self) -> bool {
        true
    }

    fn stiffness(&self, e: usize, ctx: &StiffnessContext) -> ElementStiffness {
        let (g, khg) = (&self.geometry[e], self.hourglass_stiffness[e]);
        let el = *ctx.laws[self.material[e] as usize].elastic();
        let mut k = vec![0.0; 24 * 24];
        for j in 0..24 {
            let mut du = [[0.0; 3]; 8];
            du[j / 3][j % 3] = 1.0;
            let mut s = [0.0; 6];
            el.update_3d(&mut s, &hex8::strain_increment(g, &du));
            let q = hex8::hourglass_increment(g, &du);
            let fe = hex8::internal_force(g, &s, &q, khg);
            for (i, f) in fe.as_flattened().iter().enumerate() {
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

    fn values(&self, i: usize, st: &HexState, input: &OutputInput) -> ElementValues {
        let e = hex8::strain_increment(&self.geometry[i], &gather(&self.conn[i], input.u));
        let law = &input.laws[self.material[i] as usize];
        let (strain, plastic_strain) = continuum::strains_3d(law, e, &st.point.stress);
        ElementValues {
            stress: st.point.stress,
            mises: crate::material::mises(&st.point.stress),
            peeq: st.point.plastic.peeq,
            strain,
            plastic_strain,
        }
    }
}

#[derive(Default)]
pub struct Builder {
    block: HexBlock,
}

impl FamilyBuilder for Builder {
    fn types(&self) -> &[ElementType] {
        &[ElementType::C3D8R]
    }

    fn add(&mut self, e: usize, ctx: &mut BuildContext) -> Result<(), DeckError> {
        let (mi, _) = ctx.solid(e)?;
        let rho = ctx.density(e, mi)?;
        let g = hex8::geometry(&ctx.coordinates(e)).map_err(|m| ctx.element_error(e, m))?;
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
        let k_hg = hourglass_scale(ctx, e)
            * hex8::hourglass_stiffness(&g, elastic.dilatational_modulus(), elastic.shear);
        let w = continuum::hex_max_frequency(&g, elastic.lambda, elastic.shear, k_hg, rho);
        let b = &mut self.block;
        b.elements.push(e);
        b.conn.push(ctx.connectivity(e));
        b.material.push(mi as u32);
        b.dt_factor
            .push(2.0 * mat.wave_speed_3d / (w * g.char_length));
        b.hourglass_stiffness.push(k_hg);
        if b.packs.last().is_none_or(|p| p.live() == PACK) {
            b.packs.push(Hex8Pack::default());
        }
        let element = Hex8Element {
            geometry: &g,
            hourglass_stiffness: k_hg,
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
