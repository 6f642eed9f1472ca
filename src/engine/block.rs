//! One element family as the engine sees it, and the one parallel loop over all of them.
//!
//! A family (C3D8R, B21, SPRINGA, ...) implements [`ElementBlock`]: its immutable set-up
//! (connectivity, reference geometry, constants) is the block; what evolves in each element
//! (stresses, hourglass modes, bolt shortenings) is its `State`, kept by the caller in the
//! run's [`crate::state::State`]. One call of [`ElementBlock::update`] turns one element's
//! displacement increment into its nodal forces, its energy increment and, when asked, its
//! stable time increment on the current geometry, in the same pass (as OpenRadioss's
//! element routines return DT2T with the forces).
//!
//! Determinism: every element writes its nodal forces into its own slots of a force slab
//! (no two elements share a slot); the engine then gathers the slab into nodal forces in a
//! fixed order. Energies are accumulated element after element within a chunk of [`CHUNK`]
//! elements, and the chunk sums are added in chunk order. So results are bit-identical for
//! any number of threads (and the slab contributions are what ranks exchange under MPI).
//!
//! Families with element packs (C3D8R, C3D8, CPS4R) override [`ElementBlock::update_chunk`]
//! and run a chunk eight elements at a time in vector lanes ([`crate::element::lanes`]);
//! the packs perform each element's scalar operations in the scalar order and the chunk's
//! energies are still added element after element, so the results are the bits of the
//! element-by-element loop ([`KernelPath::Scalar`], `RAILFE_SCALAR=1`).
//!
//! [`Block`] is the object-safe face of the same thing, implemented for every
//! `ElementBlock` by the generic driver below; the engine keeps `Vec<Box<dyn Block>>` and
//! each block's state as plain `f64`s (a `Pod` state type viewed in place), so the whole
//! state serializes without knowing the families.

use super::time_increment::StableIncrement;
use crate::element::lanes::{Backend, Isa};
use crate::energy::EnergyIncrement;
use crate::material::Law;
use crate::model::ElementType;
use bytemuck::Pod;
use rayon::prelude::*;

/// Elements per parallel work item; fixed so that energy sums do not depend on threads.
pub const CHUNK: usize = 256;

/// Which kernels the driver runs for the families that have element packs.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum KernelPath {
    /// Element by element through [`ElementBlock::update`].
    Scalar,
    /// Packs of [`crate::element::lanes::PACK`] elements with these lanes (families without
    /// packs run element by element). Exact backends only: the bits of `Scalar`.
    Packs(Backend),
}

impl KernelPath {
    /// The path of this process, read once from the environment: `RAILFE_SCALAR=1` forces
    /// the element-by-element loop; `RAILFE_PACK_ISA=avx2|scalar` narrows the lanes (for
    /// measurements: the default is the widest this CPU has, AVX-512 or AVX2).
    pub fn process() -> KernelPath {
        static PATH: std::sync::OnceLock<KernelPath> = std::sync::OnceLock::new();
        *PATH.get_or_init(|| {
            let var = |k: &str| std::env::var(k).unwrap_or_default();
            if !matches!(var("RAILFE_SCALAR").as_str(), "" | "0") {
                return KernelPath::Scalar;
            }
            let isa = match var("RAILFE_PACK_ISA").to_ascii_lowercase().as_str() {
                "scalar" => Some(Isa::Scalar),
                "avx2" => Some(Isa::Avx2),
                "avx512" => Some(Isa::Avx512),
                _ => None,
            };
            KernelPath::Packs(
                isa.and_then(|i| Backend::new(i, false))
                    .unwrap_or_else(Backend::detect),
            )
        })
    }
}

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
pub struct PassInput<'a> {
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
    /// Compute each continuum element's stable increment on its deformed geometry in this
    /// pass (the engine asks every few increments).
    pub stable_increment: bool,
    /// Mass scaling: each model element's stable increment factor sqrt(mass factor)
    /// (empty: none).
    pub dt_scale: &'a [f64],
}

impl PassInput<'_> {
    /// The stable increment of model element `e` under the mass scaling in force.
    #[inline]
    pub fn scaled(&self, e: usize, dt: f64) -> f64 {
        scaled(self.dt_scale, e, dt)
    }
}

/// `dt` of model element `e` times its mass scaling factor's square root, `dt` itself
/// (the same bits) without mass scaling.
#[inline]
pub fn scaled(dt_scale: &[f64], e: usize, dt: f64) -> f64 {
    match dt_scale.get(e) {
        Some(&f) => dt * f,
        None => dt,
    }
}

/// What the stable increment of a connector or beam needs to know about its nodes.
pub struct DtContext<'a> {
    pub x0: &'a [[f64; 3]],
    pub u: &'a [[f64; 3]],
    pub bulk_viscosity: (f64, f64),
    pub materials: &'a [MaterialConstants],
    /// Mass a node presents along a unit direction (its lumped mass, a rigid body's
    /// effective mass at that point, infinite when it has none).
    pub node_mass: &'a (dyn Fn(usize, [f64; 3]) -> f64 + Sync),
    /// Mass scaling: each model element's stable increment factor (empty: none).
    pub dt_scale: &'a [f64],
}

/// Displacements of the whole model at which output values are read, and the material
/// laws (the elastic compliance that separates the plastic strain from the total).
pub struct OutputInput<'a> {
    pub x0: &'a [[f64; 3]],
    pub u: &'a [[f64; 3]],
    pub ur: &'a [[f64; 3]],
    pub laws: &'a [Law],
}

/// Energies and stable increment of a chunk of elements.
#[derive(Clone, Copy, Debug)]
pub struct ChunkResult {
    pub energy: EnergyIncrement,
    pub dt: StableIncrement,
}

impl Default for ChunkResult {
    fn default() -> Self {
        ChunkResult {
            energy: EnergyIncrement::default(),
            dt: StableIncrement::NONE,
        }
    }
}

/// Stress, Mises, PEEQ and strains of one element now (connectors: the axial force as S11).
///
/// Strains in the stress's component order (11, 22, 33, 12, 13, 23), shears as engineering
/// strains gamma_ij as ABAQUS writes E: `strain` is the total small strain E (railfe's
/// elements are small-strain, so the logarithmic strain LE is the same numbers) and
/// `plastic_strain` PE. Continuum elements only; NaN for elements that have none (beams,
/// trusses, connectors, rigid and massless elements).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ElementValues {
    pub stress: [f64; 6],
    pub mises: f64,
    pub peeq: f64,
    pub strain: [f64; 6],
    pub plastic_strain: [f64; 6],
}

impl Default for ElementValues {
    fn default() -> Self {
        ElementValues {
            stress: [0.0; 6],
            mises: 0.0,
            peeq: 0.0,
            strain: [f64::NAN; 6],
            plastic_strain: [f64::NAN; 6],
        }
    }
}

/// The dense stiffness of one element: `k` is row-major over `dofs`, each dof
/// `6 * node + component` (components 0-2 translations, 3-5 rotations).
#[derive(Clone, Debug, Default)]
pub struct ElementStiffness {
    pub dofs: Vec<usize>,
    pub k: Vec<f64>,
}

/// How an element is drawn in VTK.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum CellShape {
    Vertex,
    Line,
    Quad,
    Hexahedron,
}

impl CellShape {
    pub fn of(etype: ElementType) -> CellShape {
        match etype.node_count() {
            1 => CellShape::Vertex,
            2 => CellShape::Line,
            4 => CellShape::Quad,
            _ => CellShape::Hexahedron,
        }
    }
}

/// One homogeneous block of elements of one family.
pub trait ElementBlock: Send + Sync {
    /// What evolves in one element; plain `f64`s (Pod) so that the state of every block
    /// is one serializable array.
    type State: Pod + Default + Send + Sync;
    /// Nodes per element: force slots per element in the slab.
    const NODES: usize;
    /// True when the element also writes nodal moments (beams).
    const MOMENTS: bool = false;

    fn element_type(&self) -> ElementType;
    /// Model index of each element of the block.
    fn elements(&self) -> &[usize];
    /// Node indices of element `i` of the block.
    fn nodes(&self, i: usize) -> &[u32];
    /// The state of element `i` before the first increment.
    fn initial_state(&self, _i: usize) -> Self::State {
        Self::State::default()
    }

    /// Internal forces (and moments) of element `i` at n+1 into its slots; its energy
    /// increment added to `acc.energy`; with `input.stable_increment`, its stable
    /// increment on the deformed geometry min-ed into `acc.dt`.
    fn update(
        &self,
        i: usize,
        input: &PassInput,
        state: &mut Self::State,
        forces: &mut [[f64; 3]],
        moments: &mut [[f64; 3]],
        acc: &mut ChunkResult,
    );

    /// Elements `first .. first + states.len()` (one chunk, `first` a multiple of
    /// [`CHUNK`]) in order, as [`ElementBlock::update`] each: forces into `forces` (and
    /// `moments`), `NODES` slots per element. The default is that loop; families with
    /// element packs override it for [`KernelPath::Packs`] and must give its bits.
    #[allow(clippy::too_many_arguments)]
    fn update_chunk(
        &self,
        first: usize,
        input: &PassInput,
        _path: KernelPath,
        states: &mut [Self::State],
        forces: &mut [[f64; 3]],
        moments: &mut [[f64; 3]],
        acc: &mut ChunkResult,
    ) {
        update_each(self, first, input, states, forces, moments, acc)
    }

    /// A chunk's accumulated energies as the energy balance books them (beams and bolts
    /// add the tensioning work to the strain energy here).
    fn finish_chunk(&self, acc: ChunkResult) -> ChunkResult {
        acc
    }

    /// Stable increment of element `i` now (before the safety factor); infinite when it
    /// sets no limit.
    fn stable_increment(&self, i: usize, state: &Self::State, ctx: &DtContext) -> f64;

    /// True when the stable increment changes as the mesh deforms (continuum elements):
    /// the engine then refreshes it during a step through `update`; otherwise it is
    /// taken once per step.
    fn deforms_increment(&self) -> bool {
        false
    }

    /// Element stiffness about the reference configuration (for `*Frequency`). The
    /// default probes `update` with small unit displacements of each dof from a fresh
    /// state, which is exact for linear total- and incremental-form kernels.
    fn stiffness(&self, i: usize, ctx: &StiffnessContext) -> ElementStiffness {
        probe_stiffness(self, i, ctx)
    }

    /// Output values of element `i`.
    fn values(&self, i: usize, state: &Self::State, input: &OutputInput) -> ElementValues;

    /// Hold the axial force of bolt element `i` at `force` (NaN: keep its length); false
    /// when the family cannot be a bolt.
    fn set_pretension(&self, _state: &mut Self::State, _force: f64) -> bool {
        false
    }
}

/// The element-by-element loop over a chunk (the default [`ElementBlock::update_chunk`]).
pub fn update_each<B: ElementBlock + ?Sized>(
    block: &B,
    first: usize,
    input: &PassInput,
    states: &mut [B::State],
    forces: &mut [[f64; 3]],
    moments: &mut [[f64; 3]],
    acc: &mut ChunkResult,
) {
    let n = B::NODES;
    for (k, s) in states.iter_mut().enumerate() {
        let mm: &mut [[f64; 3]] = if B::MOMENTS {
            &mut moments[n * k..n * k + n]
        } else {
            &mut []
        };
        block.update(first + k, input, s, &mut forces[n * k..n * k + n], mm, acc);
    }
}

/// What the default stiffness probe needs.
pub struct StiffnessContext<'a> {
    pub x0: &'a [[f64; 3]],
    pub laws: &'a [Law],
    pub materials: &'a [MaterialConstants],
    pub planar: bool,
}

/// Stiffness by probing `update` (see [`ElementBlock::stiffness`]): each translation (and,
/// for beams, rotation) of each node is moved by a small `h` from the reference state;
/// column j of K is -(f(h e_j) - f(0)) ... with the internal-force sign of the slab: the
/// slab holds the force the element needs (K u), so column j is f(h e_j) / h.
fn probe_stiffness<B: ElementBlock + ?Sized>(
    block: &B,
    i: usize,
    ctx: &StiffnessContext,
) -> ElementStiffness {
    let nodes: Vec<usize> = block.nodes(i).iter().map(|&n| n as usize).collect();
    let comps: Vec<usize> = match (ctx.planar, B::MOMENTS) {
        (true, false) => vec![0, 1],
        (true, true) => vec![0, 1, 5],
        (false, false) => vec![0, 1, 2],
        (false, true) => vec![0, 1, 2, 3, 4, 5],
    };
    let dofs: Vec<usize> = nodes
        .iter()
        .flat_map(|&n| comps.iter().map(move |&c| 6 * n + c))
        .collect();
    let n_all = ctx.x0.len();
    let size = nodes
        .iter()
        .map(|&a| {
            nodes
                .iter()
                .map(|&b| crate::geom::norm(crate::geom::sub(ctx.x0[a], ctx.x0[b])))
                .fold(0.0, f64::max)
        })
        .fold(0.0, f64::max)
        .max(1.0e-3);
    let h = 1e-7 * size;
    let m = dofs.len();
    let mut k = vec![0.0; m * m];
    let zero = vec![[0.0; 3]; n_all];
    let mut du = zero.clone();
    let mut dur = zero.clone();
    let mut forces = vec![[0.0; 3]; B::NODES];
    let mut moments = vec![[0.0; 3]; if B::MOMENTS { B::NODES } else { 0 }];
    for (j, &dof) in dofs.iter().enumerate() {
        let (node, c) = (dof / 6, dof % 6);
        if c < 3 {
            du[node][c] = h;
        } else {
            dur[node][c - 3] = h;
        }
        let input = PassInput {
            du: &du,
            dur: &dur,
            u: &du,
            ur: &dur,
            v: &zero,
            x0: ctx.x0,
            dt: 1.0,
            bulk_viscosity: (0.0, 0.0),
            laws: ctx.laws,
            materials: ctx.materials,
            stable_increment: false,
            dt_scale: &[],
        };
        let mut state = block.initial_state(i);
        let mut acc = ChunkResult::default();
        block.update(i, &input, &mut state, &mut forces, &mut moments, &mut acc);
        for (r, &row) in dofs.iter().enumerate() {
            let local = nodes.iter().position(|&n| n == row / 6).unwrap_or(0);
            let rc = row % 6;
            let f = if rc < 3 {
                forces[local][rc]
            } else {
                moments[local][rc - 3]
            };
            k[r * m + j] = f / h;
        }
        if c < 3 {
            du[node][c] = 0.0;
        } else {
            dur[node][c - 3] = 0.0;
        }
    }
    symmetrise(&mut k, m);
    ElementStiffness { dofs, k }
}

/// Average K with its transpose (removes the round-off of a probe).
pub fn symmetrise(k: &mut [f64], n: usize) {
    for i in 0..n {
        for j in 0..i {
            let s = 0.5 * (k[i * n + j] + k[j * n + i]);
            k[i * n + j] = s;
            k[j * n + i] = s;
        }
    }
}

/// The object-safe block the engine stores: the generic driver of an [`ElementBlock`]
/// over fixed chunks, with the state as a flat `f64` array.
pub trait Block: Send + Sync {
    fn element_type(&self) -> ElementType;
    fn len(&self) -> usize;
    fn is_empty(&self) -> bool {
        self.len() == 0
    }
    fn elements(&self) -> &[usize];
    fn nodes(&self, i: usize) -> &[u32];
    /// Force (and moment) slots of the whole block: nodes per element x elements.
    fn force_slots(&self) -> usize;
    fn moment_slots(&self) -> usize;
    /// Number of chunks (energy partial sums) of the block.
    fn chunks(&self) -> usize {
        self.len().div_ceil(CHUNK)
    }
    fn initial_state(&self) -> Vec<f64>;
    /// Internal forces of every element into the block's slabs; per-chunk results into
    /// `chunks` (length [`Block::chunks`]); returns their sum in chunk order. Runs the
    /// process's [`KernelPath`].
    fn internal_force(
        &self,
        input: &PassInput,
        state: &mut [f64],
        forces: &mut [[f64; 3]],
        moments: &mut [[f64; 3]],
        chunks: &mut [ChunkResult],
    ) -> ChunkResult {
        self.internal_force_with(KernelPath::process(), input, state, forces, moments, chunks)
    }
    /// [`Block::internal_force`] with a given kernel path.
    fn internal_force_with(
        &self,
        path: KernelPath,
        input: &PassInput,
        state: &mut [f64],
        forces: &mut [[f64; 3]],
        moments: &mut [[f64; 3]],
        chunks: &mut [ChunkResult],
    ) -> ChunkResult;
    fn deforms_increment(&self) -> bool;
    /// The block's smallest stable increment now.
    fn stable_increment(&self, state: &[f64], ctx: &DtContext) -> StableIncrement;
    /// Every element's stable increment now, as (model element index, increment), appended
    /// to `out` (for `railfe check`'s list of the smallest elements).
    fn element_increments(&self, state: &[f64], ctx: &DtContext, out: &mut Vec<(usize, f64)>);
    fn stiffness(&self, i: usize, ctx: &StiffnessContext) -> ElementStiffness;
    fn values(&self, i: usize, state: &[f64], input: &OutputInput) -> ElementValues;
    fn set_pretension(&self, i: usize, state: &mut [f64], force: f64) -> bool;
    /// The concrete block, for output that only one family has (beam section forces).
    fn as_any(&self) -> &dyn std::any::Any;
}

fn view<S: Pod>(state: &[f64]) -> &[S] {
    bytemuck::cast_slice(state)
}

fn view_mut<S: Pod>(state: &mut [f64]) -> &mut [S] {
    bytemuck::cast_slice_mut(state)
}

impl<B: ElementBlock + 'static> Block for B {
    fn element_type(&self) -> ElementType {
        ElementBlock::element_type(self)
    }
    fn len(&self) -> usize {
        ElementBlock::elements(self).len()
    }
    fn elements(&self) -> &[usize] {
        ElementBlock::elements(self)
    }
    fn nodes(&self, i: usize) -> &[u32] {
        ElementBlock::nodes(self, i)
    }
    fn force_slots(&self) -> usize {
        B::NODES * Block::len(self)
    }
    fn moment_slots(&self) -> usize {
        if B::MOMENTS {
            B::NODES * Block::len(self)
        } else {
            0
        }
    }
    fn initial_state(&self) -> Vec<f64> {
        let states: Vec<B::State> = (0..Block::len(self))
            .map(|i| ElementBlock::initial_state(self, i))
            .collect();
        bytemuck::cast_slice(&states).to_vec()
    }

    fn internal_force_with(
        &self,
        path: KernelPath,
        input: &PassInput,
        state: &mut [f64],
        forces: &mut [[f64; 3]],
        moments: &mut [[f64; 3]],
        chunks: &mut [ChunkResult],
    ) -> ChunkResult {
        let states = view_mut::<B::State>(state);
        let n = B::NODES;
        let chunk = |c: usize,
                     st: &mut [B::State],
                     f: &mut [[f64; 3]],
                     m: &mut [[f64; 3]],
                     out: &mut ChunkResult| {
            let mut acc = ChunkResult::default();
            self.update_chunk(c * CHUNK, input, path, st, f, m, &mut acc);
            *out = self.finish_chunk(acc);
        };
        if B::MOMENTS {
            (
                states.par_chunks_mut(CHUNK),
                forces.par_chunks_mut(n * CHUNK),
                moments.par_chunks_mut(n * CHUNK),
                chunks.par_iter_mut(),
            )
                .into_par_iter()
                .enumerate()
                .for_each(|(c, (st, f, m, out))| chunk(c, st, f, m, out));
        } else {
            (
                states.par_chunks_mut(CHUNK),
                forces.par_chunks_mut(n * CHUNK),
                chunks.par_iter_mut(),
            )
                .into_par_iter()
                .enumerate()
                .for_each(|(c, (st, f, out))| chunk(c, st, f, &mut [], out));
        }
        let mut total = ChunkResult::default();
        for c in chunks.iter() {
            total.energy += c.energy;
            total.dt = total.dt.min(c.dt);
        }
        total
    }

    fn deforms_increment(&self) -> bool {
        ElementBlock::deforms_increment(self)
    }

    fn stable_increment(&self, state: &[f64], ctx: &DtContext) -> StableIncrement {
        let states = view::<B::State>(state);
        let elements = ElementBlock::elements(self);
        (0..elements.len())
            .into_par_iter()
            .with_min_len(CHUNK)
            .map(|i| StableIncrement {
                dt: scaled(
                    ctx.dt_scale,
                    elements[i],
                    ElementBlock::stable_increment(self, i, &states[i], ctx),
                ),
                element: Some(elements[i]),
            })
            .reduce(|| StableIncrement::NONE, StableIncrement::min)
    }

    fn element_increments(&self, state: &[f64], ctx: &DtContext, out: &mut Vec<(usize, f64)>) {
        let states = view::<B::State>(state);
        let elements = ElementBlock::elements(self);
        out.extend((0..elements.len()).map(|i| {
            let dt = ElementBlock::stable_increment(self, i, &states[i], ctx);
            (elements[i], scaled(ctx.dt_scale, elements[i], dt))
        }));
    }

    fn stiffness(&self, i: usize, ctx: &StiffnessContext) -> ElementStiffness {
        ElementBlock::stiffness(self, i, ctx)
    }

    fn values(&self, i: usize, state: &[f64], input: &OutputInput) -> ElementValues {
        ElementBlock::values(self, i, &view::<B::State>(state)[i], input)
    }

    fn set_pretension(&self, i: usize, state: &mut [f64], force: f64) -> bool {
        ElementBlock::set_pretension(self, &mut view_mut::<B::State>(state)[i], force)
    }
    fn as_any(&self) -> &dyn std::any::Any {
        self
    }
}

/// Element `i`'s state in a block's state array, for a caller that knows the block's type
/// (see [`Block::as_any`]).
pub fn element_state<S: Pod>(state: &[f64], i: usize) -> &S {
    &view::<S>(state)[i]
}

/// Gather the nodes of an element from a nodal array.
#[inline]
pub fn gather<const N: usize>(conn: &[u32; N], a: &[[f64; 3]]) -> [[f64; 3]; N] {
    std::array::from_fn(|i| a[conn[i] as usize])
}
