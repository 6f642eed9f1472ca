//! The prepared problem, immutable: what the steps need to advance a [`State`], and
//! nothing that evolves.
//!
//! [`prepare`] turns a `Model` into an [`Engine`] and the [`State`] a run starts from:
//! element blocks (one per family, [`block::Block`]), lumped nodal masses and rotary
//! inertias, rigid bodies, ties, contact configuration, and the gather map of the force
//! slab. The engine holds no `Model`: what output and messages need of it (node and
//! element names, cells) is in [`Mesh`].
//!
//! [`Workspace`] holds the scratch buffers of the time loop (the force slabs, per-chunk
//! energies, search caches): they are sized once, rebuilt at will, never saved.

pub mod amplitude;
pub mod block;
pub mod blocks;
pub mod boundary;
pub mod equation;
pub use crate::element::bulk_viscosity;
pub mod loads;
pub mod prepare;
pub mod rigid;
pub mod tie;
pub mod time_increment;

pub use prepare::prepare;

use crate::material::Law;
use crate::model::{ElementType, Model};
use crate::state::State;
use block::{Block, ChunkResult, MaterialConstants};

/// Where each node's internal force comes from in the slab: `ptr[n]..ptr[n+1]` index
/// `slots`, in a fixed order.
#[derive(Clone, Debug, Default)]
pub struct GatherMap {
    pub ptr: Vec<u32>,
    pub slots: Vec<u32>,
}

impl GatherMap {
    fn from_slots(n_nodes: usize, slot_nodes: &[u32]) -> Self {
        let mut count = vec![0u32; n_nodes + 1];
        for &n in slot_nodes {
            count[n as usize + 1] += 1;
        }
        for i in 0..n_nodes {
            count[i + 1] += count[i];
        }
        let mut fill = count.clone();
        let mut slots = vec![0u32; slot_nodes.len()];
        for (s, &n) in slot_nodes.iter().enumerate() {
            slots[fill[n as usize] as usize] = s as u32;
            fill[n as usize] += 1;
        }
        GatherMap { ptr: count, slots }
    }
}

/// Block and position of an element with internal forces.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Slot {
    pub block: u32,
    pub index: u32,
}

/// What output and messages need to know of the model's mesh: names and cells.
#[derive(Clone, Debug, Default)]
pub struct Mesh {
    /// Node coordinates as the model gives them (before ties adjust slave nodes).
    pub coordinates: Vec<[f64; 3]>,
    pub instances: Vec<String>,
    pub node_label: Vec<u64>,
    pub node_instance: Vec<Option<u32>>,
    pub element_label: Vec<u64>,
    pub element_instance: Vec<Option<u32>>,
    pub element_type: Vec<ElementType>,
    /// Node indices of every element, flat, with `element_ptr` offsets.
    pub element_nodes: Vec<u32>,
    pub element_ptr: Vec<u32>,
}

impl Mesh {
    pub fn of(model: &Model) -> Mesh {
        let mut m = Mesh {
            coordinates: model.nodes.iter().map(|n| n.x).collect(),
            instances: model.instances.clone(),
            node_label: model.nodes.iter().map(|n| n.label).collect(),
            node_instance: model
                .nodes
                .iter()
                .map(|n| n.instance.map(|i| i as u32))
                .collect(),
            element_label: model.elements.iter().map(|e| e.label).collect(),
            element_instance: model
                .elements
                .iter()
                .map(|e| e.instance.map(|i| i as u32))
                .collect(),
            element_type: model.elements.iter().map(|e| e.etype).collect(),
            element_nodes: Vec::new(),
            element_ptr: vec![0],
        };
        for e in &model.elements {
            m.element_nodes.extend(e.nodes.iter().map(|&n| n as u32));
            m.element_ptr.push(m.element_nodes.len() as u32);
        }
        m
    }

    pub fn node_count(&self) -> usize {
        self.node_label.len()
    }

    pub fn element_count(&self) -> usize {
        self.element_label.len()
    }

    /// `N12`, or `Rail-1.N12` inside an instance (as `Model::node_name`).
    pub fn node_name(&self, n: usize) -> String {
        match self.node_instance[n] {
            Some(i) => format!("{}.N{}", self.instances[i as usize], self.node_label[n]),
            None => format!("N{}", self.node_label[n]),
        }
    }

    /// `E7`, or `Rail-1.E7` (as `Model::element_name`).
    pub fn element_name(&self, e: usize) -> String {
        match self.element_instance[e] {
            Some(i) => format!("{}.E{}", self.instances[i as usize], self.element_label[e]),
            None => format!("E{}", self.element_label[e]),
        }
    }

    /// "element E7 (C3D8R)".
    pub fn describe_element(&self, e: usize) -> String {
        format!(
            "element {} ({})",
            self.element_name(e),
            self.element_type[e].name()
        )
    }

    pub fn element_nodes(&self, e: usize) -> &[u32] {
        &self.element_nodes[self.element_ptr[e] as usize..self.element_ptr[e + 1] as usize]
    }
}

/// The prepared problem: everything the time loop needs, nothing it must allocate.
pub struct Engine {
    pub mesh: Mesh,
    pub planar: bool,
    pub x0: Vec<[f64; 3]>,
    /// Lumped translational mass per node (rigid-body nodes: moved to their body).
    pub mass: Vec<f64>,
    /// Lumped rotary inertia per node and rotation dof.
    pub inertia: Vec<[f64; 3]>,
    /// False for models without rotational dofs (continuum only): the nodal loops then
    /// skip the rotation arrays.
    pub has_rotations: bool,
    /// True when some material has mass-proportional damping.
    pub has_damping: bool,
    /// Mass-proportional damping coefficient alpha per node (mass-weighted mean of the
    /// materials of the elements around it).
    pub damping_alpha: Vec<f64>,
    /// Lumped mass each element gives to each of its nodes (for gravity on element sets).
    pub element_nodal_mass: Vec<f64>,
    pub laws: Vec<Law>,
    pub materials: Vec<MaterialConstants>,
    pub blocks: Vec<Box<dyn Block>>,
    /// First force and moment slot of each block in the slabs.
    pub slab_start: Vec<(usize, usize)>,
    pub gather: GatherMap,
    pub mgather: GatherMap,
    /// The block slot of every model element (None: no internal force).
    pub slots: Vec<Option<Slot>>,
    pub rigid: Vec<rigid::RigidBody>,
    /// For each node: the rigid body it belongs to (as slave or reference), if any.
    pub rigid_of_node: Vec<Option<u32>>,
    /// Tied slave nodes and their masters.
    pub ties: tie::TieSet,
    /// `*Equation` constraints, resolved to independent dofs.
    pub equations: equation::EquationSet,
    /// Contact pairs as configured (their state is in `State::contact`).
    pub contact: crate::contact::ContactSet,
    /// Things preparation noticed and accepted (untied slave nodes, ...).
    pub warnings: Vec<String>,
}

impl Engine {
    pub fn node_count(&self) -> usize {
        self.x0.len()
    }

    pub fn element_count(&self) -> usize {
        self.mesh.element_count()
    }

    /// Elements with internal forces.
    pub fn active_element_count(&self) -> usize {
        self.blocks.iter().map(|b| b.len()).sum()
    }

    /// Total mass of the model (deformable nodes plus rigid bodies).
    pub fn total_mass(&self) -> f64 {
        self.mass.iter().sum::<f64>() + self.rigid.iter().map(|r| r.props.mass).sum::<f64>()
    }

    /// Scratch buffers for running this engine.
    pub fn workspace(&self) -> Workspace {
        let n = self.node_count();
        let nf: usize = self.blocks.iter().map(|b| b.force_slots()).sum();
        let nm: usize = self.blocks.iter().map(|b| b.moment_slots()).sum();
        Workspace {
            slab: vec![[0.0; 3]; nf],
            mslab: vec![[0.0; 3]; nm],
            chunks: self
                .blocks
                .iter()
                .map(|b| vec![ChunkResult::default(); b.chunks()])
                .collect(),
            v_next: vec![[0.0; 3]; n],
            vr_next: vec![[0.0; 3]; n],
            node_sums: vec![[0.0; 3]; n.div_ceil(NODE_CHUNK)],
            contact: crate::contact::ContactCache::new(&self.contact),
            contact_seconds: 0.0,
        }
    }
}

/// Nodes per partial sum of the nodal energy loop (fixed: sums do not depend on threads;
/// changing it changes the rounding of ALLKE and ALLVD).
pub const NODE_CHUNK: usize = 1024;

/// Nodes per parallel work item of the nodal loops without sums (accelerations, positions,
/// gather): any size gives the same bits. Smaller than [`NODE_CHUNK`] so that the 4143
/// nodes of the 2D default example make 17 items for two threads, not 5 (3 : 2).
pub const NODE_SPLIT: usize = 256;

/// Scratch buffers of the time loop: sized once, rebuilt at will, never saved.
pub struct Workspace {
    /// Force slab (translational) and moment slab.
    pub slab: Vec<[f64; 3]>,
    pub mslab: Vec<[f64; 3]>,
    /// Per-block, per-chunk energies and stable increments of the last pass.
    pub chunks: Vec<Vec<ChunkResult>>,
    /// Half-step velocities being computed.
    pub v_next: Vec<[f64; 3]>,
    pub vr_next: Vec<[f64; 3]>,
    /// Per-chunk partial sums of the nodal energies.
    pub node_sums: Vec<[f64; 3]>,
    /// The contact pairs' search caches (rebuilt from the state's grid anchors).
    pub contact: crate::contact::ContactCache,
    /// Wall time spent in contact so far.
    pub contact_seconds: f64,
}

/// The state a run starts from: initial velocities, element states, unrotated bodies.
pub fn initial_state(engine: &Engine, model: &Model) -> State {
    let n = engine.node_count();
    let mut state = State {
        nodal: crate::state::NodalState::new(n),
        blocks: engine.blocks.iter().map(|b| b.initial_state()).collect(),
        rigid_rotation: vec![rigid::IDENTITY; engine.rigid.len()],
        contact: crate::contact::ContactState::new(&engine.contact),
        ..Default::default()
    };
    state.clock.dt_min = f64::INFINITY;
    for iv in &model.initial_velocities {
        let d = (iv.dof - 1) as usize;
        if d < 3 {
            state.nodal.v[iv.node][d] = iv.value;
        } else {
            state.nodal.vr[iv.node][d - 3] = iv.value;
        }
    }
    sync_rigid_velocities(engine, &mut state);
    state
}

/// Set the velocities of rigid-body nodes from their reference node (after initial
/// conditions): v_i = v_ref + w x r_i.
pub fn sync_rigid_velocities(engine: &Engine, state: &mut State) {
    for (b, body) in engine.rigid.iter().enumerate() {
        let rot = state.rigid_rotation[b];
        let st = &mut state.nodal;
        let r = body.ref_node;
        let vref = st.v[r];
        let w = st.vr[r];
        for (i, &n) in body.nodes.iter().enumerate() {
            let off = body.offset(&rot, i);
            let c = crate::geom::cross(w, off);
            st.v[n as usize] = std::array::from_fn(|k| vref[k] + c[k]);
            st.vr[n as usize] = w;
        }
    }
}
