//! The arrays of one field frame, captured from the state into buffers allocated once:
//! what [`super::observers::FrameObserver`] writes at every frame and what
//! [`super::peaks::PeakFrames`] holds of the state at each history column's peak until the
//! step's end. Capturing allocates nothing: the buffers are sized for the selection when
//! the `FrameData` is made.

use super::observers::View;
use super::requests::{self, FieldSelection, NodeQuantity};
use crate::engine::block::ElementValues;
use crate::engine::Engine;
use rayon::prelude::*;

/// Elements per parallel task.
const CHUNK: usize = 512;

/// A point or cell array ready for the writer: name, components, values.
pub type Array = (&'static str, usize, Vec<f64>);

/// The state's output at one time, as the selection asks for it.
#[derive(Clone, Debug)]
pub struct FrameData {
    pub selection: FieldSelection,
    /// Total time of the captured state (NaN before the first capture).
    pub time: f64,
    /// The selected nodal quantities, in the selection's order.
    nodal: Vec<Vec<[f64; 3]>>,
    /// Contact forces on the nodes (empty when CFORCE is not selected).
    cforce: Vec<[f64; 3]>,
    /// Node rotations UR (empty unless asked for: the beam profiles turn the sections by them).
    pub ur: Vec<[f64; 3]>,
    /// Displacements U (empty unless asked for: the beam profiles need them).
    pub u: Vec<[f64; 3]>,
    /// Element values (empty when no element array is selected).
    values: Vec<ElementValues>,
}

impl FrameData {
    /// Buffers for `selection` on `engine`'s mesh; `motion` keeps U and UR as well (for the
    /// beam profiles) whatever the selection.
    pub fn new(selection: &FieldSelection, engine: &Engine, motion: bool) -> Self {
        let (nodes, elements) = (engine.node_count(), engine.element_count());
        let s = selection;
        let cells = s.stress || s.mises || s.peeq || s.strain || s.log_strain || s.plastic_strain;
        FrameData {
            selection: selection.clone(),
            time: f64::NAN,
            nodal: vec![vec![[0.0; 3]; nodes]; s.node.len()],
            cforce: vec![[0.0; 3]; if s.cforce { nodes } else { 0 }],
            ur: vec![[0.0; 3]; if motion { nodes } else { 0 }],
            u: vec![[0.0; 3]; if motion { nodes } else { 0 }],
            values: vec![ElementValues::default(); if cells { elements } else { 0 }],
        }
    }

    /// Copy the state `v` into the buffers.
    pub fn capture(&mut self, v: &View) {
        let st = &v.state.nodal;
        self.time = v.time;
        for (q, buffer) in self.selection.node.iter().zip(&mut self.nodal) {
            buffer.copy_from_slice(match q {
                NodeQuantity::U => &st.u,
                NodeQuantity::UR => &st.ur,
                NodeQuantity::V => &st.v_out,
                NodeQuantity::VR => &st.vr_out,
                NodeQuantity::A => &st.a,
                NodeQuantity::AR => &st.ar,
                NodeQuantity::RF => &st.rf,
                NodeQuantity::RM => &st.rm,
            });
        }
        if !self.cforce.is_empty() {
            self.cforce.fill([0.0; 3]);
            crate::contact::coupling::nodal_forces(&v.state.contact, &mut self.cforce);
        }
        if !self.ur.is_empty() {
            self.ur.copy_from_slice(&st.ur);
            self.u.copy_from_slice(&st.u);
        }
        let (engine, state) = (v.engine, v.state);
        self.values
            .par_chunks_mut(CHUNK)
            .enumerate()
            .for_each(|(k, chunk)| {
                for (i, values) in chunk.iter_mut().enumerate() {
                    *values = requests::element_values(engine, state, k * CHUNK + i);
                }
            });
    }

    /// Make this a copy of `other` (same selection and mesh) without allocating.
    pub fn copy_from(&mut self, other: &FrameData) {
        self.time = other.time;
        for (a, b) in self.nodal.iter_mut().zip(&other.nodal) {
            a.copy_from_slice(b);
        }
        self.cforce.copy_from_slice(&other.cforce);
        self.ur.copy_from_slice(&other.ur);
        self.u.copy_from_slice(&other.u);
        self.values.copy_from_slice(&other.values);
    }

    /// The point and cell arrays of the frame. `structure` marks the nodes of the
    /// deformable structure ([`structure_nodes`]): with U selected and any node off it,
    /// `U_DEFORMABLE` (U on the structure, 0 elsewhere) follows U.
    pub fn arrays(&self, structure: &[bool]) -> (Vec<Array>, Vec<Array>) {
        let flat = |v: &[[f64; 3]]| -> Vec<f64> { v.iter().flatten().copied().collect() };
        let mut points: Vec<Array> = Vec::new();
        for (q, data) in self.selection.node.iter().zip(&self.nodal) {
            let name = match q {
                NodeQuantity::U => "U",
                NodeQuantity::UR => "UR",
                NodeQuantity::V => "V",
                NodeQuantity::VR => "VR",
                NodeQuantity::A => "A",
                NodeQuantity::AR => "AR",
                NodeQuantity::RF => "RF",
                NodeQuantity::RM => "RM",
            };
            points.push((name, 3, flat(data)));
            // U_DEFORMABLE: U of the structure only, 0 on what travels with the vehicle, so
            // that colouring and warping show the track's millimetres, not the wheel's
            // metres of travel; written when the model has such nodes.
            if *q == NodeQuantity::U && structure.iter().any(|on| !on) {
                let u = data
                    .iter()
                    .zip(structure)
                    .flat_map(|(u, &on)| if on { *u } else { [0.0; 3] })
                    .collect();
                points.push(("U_DEFORMABLE", 3, u));
            }
        }
        if !self.cforce.is_empty() {
            points.push(("CFORCE", 3, flat(&self.cforce)));
        }
        let sel = &self.selection;
        let values = &self.values;
        let mut cells: Vec<Array> = Vec::new();
        if sel.stress {
            cells.push(("S", 6, values.iter().flat_map(|v| v.stress).collect()));
        }
        if sel.mises {
            cells.push(("MISES", 1, values.iter().map(|v| v.mises).collect()));
        }
        if sel.peeq {
            cells.push(("PEEQ", 1, values.iter().map(|v| v.peeq).collect()));
        }
        // Strains as S: 6 components, engineering shears; LE is E (small strain).
        let strain = || values.iter().flat_map(|v| v.strain).collect::<Vec<f64>>();
        if sel.strain {
            cells.push(("E", 6, strain()));
        }
        if sel.log_strain {
            cells.push(("LE", 6, strain()));
        }
        if sel.plastic_strain {
            let pe = values.iter().flat_map(|v| v.plastic_strain).collect();
            cells.push(("PE", 6, pe));
        }
        (points, cells)
    }
}

/// The union of two selections (for buffers that must hold whatever any step writes).
pub fn union(a: &FieldSelection, b: &FieldSelection) -> FieldSelection {
    let mut u = a.clone();
    for q in &b.node {
        if !u.node.contains(q) {
            u.node.push(*q);
        }
    }
    u.cforce |= b.cforce;
    u.stress |= b.stress;
    u.mises |= b.mises;
    u.peeq |= b.peeq;
    u.strain |= b.strain;
    u.log_strain |= b.log_strain;
    u.plastic_strain |= b.plastic_strain;
    u
}

/// The nodes of the deformable structure: those of a continuum or beam element that is not
/// part of a rigid body (an element all of whose nodes move with one). The others (rigid
/// wheels, point masses, the vehicle's suspension nodes) travel with the vehicle; a rigid
/// link between two deformable parts (a bolt) leaves their nodes in the structure.
pub fn structure_nodes(e: &Engine) -> Vec<bool> {
    use crate::model::ElementType::{B21, B31, C3D8, C3D8R, CPS4R};
    let mut on = vec![false; e.node_count()];
    for (i, t) in e.mesh.element_type.iter().enumerate() {
        let nodes = e.mesh.element_nodes(i);
        let rigid = nodes.iter().all(|&n| e.rigid_of_node[n as usize].is_some());
        if matches!(t, C3D8R | C3D8 | CPS4R | B21 | B31) && !rigid {
            for &n in nodes {
                on[n as usize] = true;
            }
        }
    }
    on
}

/// Borrow arrays as the writer's fields.
pub fn fields(arrays: &[Array]) -> Vec<super::vtk::Field<'_>> {
    arrays
        .iter()
        .map(|(name, components, data)| super::vtk::Field {
            name,
            components: *components,
            data,
        })
        .collect()
}
