//! CPS4R: the one-point plane-stress quadrilateral with thickness and stiffness hourglass
//! control (kernels in `element::quad4`); sigma_33 stays zero exactly.

use super::continuum::{self, PointState};
use super::{hourglass_scale, BuildContext, FamilyBuilder};
use crate::element::lanes::PACK;
use crate::element::quad4::{self, Quad4Geometry};
use crate::element::quad4_pack::{self, Quad4Element, Quad4Pack, Quad4Parts, Quad4Record};
use crate::energy::EnergyIncrement;
use crate::engine::block::{
    update_each, Block, ChunkResult, DtContext, ElementBlock, ElementStiffness, ElementValues,
    KernelPath, OutputInput, PassInput, StiffnessContext,
};
use crate::engine::bulk_viscosity;
use crate::engine::time_increment::StableIncrement;
use crate::error::DeckError;
use crate::model::ElementType;
use bytemuck::{Pod, Zeroable};

#[repr(C)]
#[derive(Clone, Copy, Debug, Default, Pod, Zeroable)]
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
    pub geometry: Vec<Quad4Geometry>,
    pub dt_factor: Vec<f64>,
    pub hourglass_stiffness: Vec<f64>,
    /// The same elements in packs of eight, pack p = elements 8p .. 8p + 8.
    pub packs: Vec<Quad4Pack>,
}

impl Quad4Record for QuadState {
    #[inline(always)]
    fn parts(&mut self) -> Quad4Parts<'_> {
        Quad4Parts {
            stress: &mut self.point.stress,
            plastic: &mut self.point.plastic,
            vol_rate: &mut self.point.vol_rate,
            hourglass: &mut self.hourglass,
        }
    }
}

impl QuadBlock {
    fn increment(
        &self,
        i: usize,
        x0: &[[f64; 3]],
        u: &[[f64; 3]],
        st: &QuadState,
        bulk: (f64, f64),
        c: f64,
    ) -> f64 {
        let x: [[f64; 2]; 4] = std::array::from_fn(|k| {
            let n = self.conn[i][k] as usize;
            [x0[n][0] + u[n][0], x0[n][1] + u[n][1]]
        });
        let length = quad4::geometry(&x).map(|g| g.char_length).unwrap_or(0.0);
        continuum::wave_limit(length, c, self.dt_factor[i], 2.0, st.point.vol_rate, bulk)
    }
}

impl QuadBlock {
    /// The in-pass stable increment of element `e` (state after its update).
    fn pass_increment(&self, e: usize, input: &PassInput, st: &QuadState) -> StableIncrement {
        let c = input.materials[self.material[e] as usize].wave_speed_plane;
        StableIncrement {
            dt: input.scaled(
                self.elements[e],
                self.increment(e, input.x0, input.u, st, input.bulk_viscosity, c),
            ),
            element: Some(self.elements[e]),
        }
    }
}

impl ElementBlock for QuadBlock {
    type State = QuadState;
    const NODES: usize = 4;

    fn element_type(&self) -> ElementType {
        ElementType::CPS4R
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
        st: &mut QuadState,
        forces: &mut [[f64; 3]],
        _moments: &mut [[f64; 3]],
        acc: &mut ChunkResult,
    ) {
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
        let (plastic, de33) =
            input.laws[mi].update_plane_stress(&mut st.point.stress, &mut st.point.plastic, &de);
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
        let w_hg =
            (st.hourglass[0] + 0.5 * dq[0]) * dq[0] + (st.hourglass[1] + 0.5 * dq[1]) * dq[1];
        st.hourglass[0] += dq[0];
        st.hourglass[1] += dq[1];
        let fh = quad4::hourglass_force(g, &st.hourglass, k_hg);
        for a in 0..4 {
            f[a][0] += fh[a][0];
            f[a][1] += fh[a][1];
            forces[a] = [f[a][0], f[a][1], 0.0];
        }
        let s_mid = [
            0.5 * (old[0] + st.point.stress[0]),
            0.5 * (old[1] + st.point.stress[1]),
            0.5 * (old[3] + st.point.stress[3]),
        ];
        let vol = g.area * t;
        acc.energy += EnergyIncrement {
            strain: vol * (s_mid[0] * de[0] + s_mid[1] * de[1] + s_mid[2] * de[2] - plastic),
            plastic: vol * plastic,
            hourglass: k_hg * w_hg,
            viscous: vol * sv * (de[0] + de[1]),
            friction: 0.0,
            work: 0.0,
        };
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
        states: &mut [QuadState],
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
            quad4_pack::update_chunk_records(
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

    fn stable_increment(&self, i: usize, st: &QuadState, ctx: &DtContext) -> f64 {
        let c = ctx.materials[self.material[i] as usize].wave_speed_plane;
        self.increment(i, ctx.x0, ctx.u, st, ctx.bulk_viscosity, c)
    }

    fn deforms_increment(&self) -> bool {
        true
    }

    fn stiffness(&self, e: usize, ctx: &StiffnessContext) -> ElementStiffness {
        let (g, t, khg) = (
            &self.geometry[e],
            self.thickness[e],
            self.hourglass_stiffness[e],
        );
        let el = *ctx.laws[self.material[e] as usize].elastic();
        let mut k = vec![0.0; 64];
        for j in 0..8 {
            let mut du = [[0.0; 2]; 4];
            du[j / 2][j % 2] = 1.0;
            let mut s = [0.0; 6];
            el.update_plane_stress(&mut s, &quad4::strain_increment(g, &du));
            let fs = quad4::stress_force(g, &s, t);
            let fh = quad4::hourglass_force(g, &quad4::hourglass_increment(g, &du), khg);
            for a in 0..4 {
                for d in 0..2 {
                    k[(2 * a + d) * 8 + j] = fs[a][d] + fh[a][d];
                }
            }
        }
        crate::engine::block::symmetrise(&mut k, 8);
        ElementStiffness {
            dofs: (0..8)
                .map(|i| 6 * self.conn[e][i / 2] as usize + i % 2)
                .collect(),
            k,
        }
    }

    fn values(&self, i: usize, st: &QuadState, input: &OutputInput) -> ElementValues {
        let conn = &self.conn[i];
        let u: [[f64; 2]; 4] = std::array::from_fn(|k| {
            let d = input.u[conn[k] as usize];
            [d[0], d[1]]
        });
        let e = quad4::strain_increment(&self.geometry[i], &u);
        let law = &input.laws[self.material[i] as usize];
        let (strain, plastic_strain) =
            continuum::strains_plane_stress(law, e, &st.point.stress, st.point.plastic.peeq);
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
    block: QuadBlock,
}

impl FamilyBuilder for Builder {
    fn types(&self) -> &[ElementType] {
        &[ElementType::CPS4R]
    }

    fn add(&mut self, e: usize, ctx: &mut BuildContext) -> Result<(), DeckError> {
        let (mi, t) = ctx.solid(e)?;
        let rho = ctx.density(e, mi)?;
        let x3: [[f64; 3]; 4] = ctx.coordinates(e);
        let x: [[f64; 2]; 4] = std::array::from_fn(|i| [x3[i][0], x3[i][1]]);
        let g = quad4::geometry(&x).map_err(|m| ctx.element_error(e, m))?;
        let mat = ctx.materials[mi];
        let nodes = &ctx.model.elements[e].nodes;
        ctx.lump.add(
            e,
            nodes,
            quad4::lumped_mass(g.area * t, rho),
            mat.damping_alpha,
        );
        if ctx.in_rigid[e] {
            return Ok(()); // moves with its rigid body: mass only, no forces
        }
        let elastic = *ctx.laws[mi].elastic();
        let k_hg = hourglass_scale(ctx, e)
            * quad4::hourglass_stiffness(&g, elastic.plane_stress_modulus(), elastic.shear, t);
        let w = continuum::quad_max_frequency(&g, elastic.young, elastic.poisson, k_hg, t, rho);
        let b = &mut self.block;
        b.elements.push(e);
        b.conn.push(ctx.connectivity(e));
        b.material.push(mi as u32);
        b.thickness.push(t);
        b.dt_factor
            .push(2.0 * mat.wave_speed_plane / (w * g.char_length));
        b.hourglass_stiffness.push(k_hg);
        if b.packs.last().is_none_or(|p| p.live() == PACK) {
            b.packs.push(Quad4Pack::default());
        }
        let element = Quad4Element {
            geometry: &g,
            thickness: t,
            hourglass_stiffness: k_hg,
            material: mi as u32,
            density: mat.density,
            wave_speed: mat.wave_speed_plane,
        };
        b.packs.last_mut().unwrap().push(&element, ctx.laws);
        b.geometry.push(g);
        Ok(())
    }

    fn finish(self: Box<Self>) -> Option<Box<dyn Block>> {
        (!self.block.elements.is_empty()).then(|| Box::new(self.block) as Box<dyn Block>)
    }
}
