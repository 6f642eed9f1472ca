//! The observers of a run: they see the engine's mesh description and the state at an
//! output time, and write files. They never drive the solution.
//!
//! - [`HistoryObserver`]: `history.csv` (the requested columns) and `energy.csv`.
//! - [`FrameObserver`]: the VTK frames and their `.pvd`.
//!
//! The run decides when each is due (its output schedules) and calls
//! [`Observer::observe`] with a [`View`] of the state at t_n.

use super::history::{ColumnStats, CsvSeries};
use super::parts::CellGroups;
use super::requests::{self, Column, FieldSelection, NodeQuantity};
use super::vtk::{Field, Mesh, VtkSeries};
use crate::energy::Energy;
use crate::engine::Engine;
use crate::error::Error;
use crate::model::Model;
use crate::state::State;
use rayon::prelude::*;
use std::path::{Path, PathBuf};

/// The state at one output time, as observers see it.
pub struct View<'a> {
    pub engine: &'a Engine,
    pub state: &'a State,
    /// The energies at this state (not yet committed by the step).
    pub energy: &'a Energy,
    /// Total time.
    pub time: f64,
}

pub trait Observer {
    fn observe(&mut self, view: &View) -> Result<(), Error>;
    /// Make everything written so far complete on disk.
    fn flush(&mut self) -> Result<(), Error>;
}

/// `history.csv` and `energy.csv`, one row per history output time.
pub struct HistoryObserver {
    columns: Vec<Column>,
    row: Vec<f64>,
    history: CsvSeries,
    energy: CsvSeries,
}

impl HistoryObserver {
    pub fn create(dir: &Path, columns: Vec<Column>) -> Result<Self, Error> {
        let history = CsvSeries::create(
            &dir.join("history.csv"),
            columns.iter().map(|c| c.name.clone()).collect(),
        )?;
        let energy = CsvSeries::create(
            &dir.join("energy.csv"),
            Energy::NAMES.iter().map(|s| s.to_string()).collect(),
        )?;
        Ok(HistoryObserver {
            row: vec![0.0; columns.len()],
            columns,
            history,
            energy,
        })
    }

    /// Continue `history.csv` and `energy.csv` in `dir` from a restart point's marks.
    pub fn resume(
        dir: &Path,
        columns: Vec<Column>,
        marks: &super::OutputMarks,
    ) -> Result<Self, Error> {
        let history = CsvSeries::resume(
            &dir.join("history.csv"),
            marks.history_bytes,
            marks
                .history_stats
                .iter()
                .map(ColumnStats::from_record)
                .collect(),
        )?;
        let energy_stats = Energy::NAMES
            .iter()
            .map(|s| ColumnStats::named(s))
            .collect();
        let energy = CsvSeries::resume(&dir.join("energy.csv"), marks.energy_bytes, energy_stats)?;
        Ok(HistoryObserver {
            row: vec![0.0; columns.len()],
            columns,
            history,
            energy,
        })
    }

    /// Where the files stand, once flushed (for a restart point).
    pub fn marks(&self) -> (u64, u64, Vec<(String, [f64; 4])>) {
        (
            self.history.bytes(),
            self.energy.bytes(),
            self.history
                .stats()
                .iter()
                .map(ColumnStats::to_record)
                .collect(),
        )
    }

    pub fn stats(&self) -> &[ColumnStats] {
        self.history.stats()
    }

    pub fn history_path(&self) -> &Path {
        self.history.path()
    }

    pub fn energy_path(&self) -> &Path {
        self.energy.path()
    }
}

impl Observer for HistoryObserver {
    fn observe(&mut self, v: &View) -> Result<(), Error> {
        requests::evaluate(v.engine, v.state, v.energy, &self.columns, &mut self.row);
        self.history.write_row(v.time, &self.row)?;
        self.energy.write_row(v.time, &v.energy.values())?;
        Ok(())
    }

    fn flush(&mut self) -> Result<(), Error> {
        self.history.flush()?;
        self.energy.flush()
    }
}

/// The VTK frames of a run and their collection.
pub struct FrameObserver {
    vtk: VtkSeries,
    /// What the current step's field output asks for.
    pub selection: FieldSelection,
    /// The nodes of the deformable structure ([`structure_nodes`]), found at the first
    /// frame; None before it.
    structure: Option<Vec<bool>>,
}

/// The nodes of the deformable structure: those of a continuum or beam element that is not
/// part of a rigid body (an element all of whose nodes move with one). The others (rigid
/// wheels, point masses, the vehicle's suspension nodes) travel with the vehicle; a rigid
/// link between two deformable parts (a bolt) leaves their nodes in the structure.
fn structure_nodes(e: &Engine) -> Vec<bool> {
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

impl FrameObserver {
    /// The mesh of the frames: `engine`'s, each cell tagged with its part and sets in `model`.
    pub fn mesh(engine: &Engine, model: &Model) -> Mesh {
        let mut mesh = Mesh::of(&engine.mesh);
        mesh.groups = CellGroups::of(model);
        mesh
    }

    /// The frames `<dir>/<job>_NNNNN.vtu` on `mesh` ([`FrameObserver::mesh`]).
    pub fn create(dir: &Path, job: &str, mesh: Mesh) -> Result<Self, Error> {
        Ok(FrameObserver {
            vtk: VtkSeries::new(dir, job, mesh)?,
            selection: FieldSelection::default(),
            structure: None,
        })
    }

    pub fn pvd_path(&self) -> PathBuf {
        self.vtk.pvd_path()
    }

    /// Continue numbering after a restart point's frames.
    pub fn resume(&mut self, frames: Vec<(f64, String)>) -> Result<(), Error> {
        self.vtk.resume(frames)
    }

    pub fn frames(&self) -> &[(f64, String)] {
        self.vtk.frames()
    }
}

impl Observer for FrameObserver {
    fn observe(&mut self, v: &View) -> Result<(), Error> {
        let (e, st) = (v.engine, &v.state.nodal);
        let sel = &self.selection;
        let flat = |v: &[[f64; 3]]| -> Vec<f64> { v.iter().flatten().copied().collect() };
        let mut point_data: Vec<(&str, Vec<f64>)> = Vec::new();
        for q in &sel.node {
            let (name, data) = match q {
                NodeQuantity::U => ("U", &st.u),
                NodeQuantity::UR => ("UR", &st.ur),
                NodeQuantity::V => ("V", &st.v_out),
                NodeQuantity::VR => ("VR", &st.vr_out),
                NodeQuantity::A => ("A", &st.a),
                NodeQuantity::AR => ("AR", &st.ar),
                NodeQuantity::RF => ("RF", &st.rf),
                NodeQuantity::RM => ("RM", &st.rm),
            };
            point_data.push((name, flat(data)));
            // U_DEFORMABLE: U of the structure only, 0 on what travels with the vehicle, so
            // that colouring and warping show the track's millimetres, not the wheel's metres
            // of travel; written when the model has such nodes.
            if *q == NodeQuantity::U {
                let structure = self.structure.get_or_insert_with(|| structure_nodes(e));
                if structure.iter().any(|on| !on) {
                    let u =
                        st.u.iter()
                            .zip(structure.iter())
                            .flat_map(|(u, &on)| if on { *u } else { [0.0; 3] })
                            .collect();
                    point_data.push(("U_DEFORMABLE", u));
                }
            }
        }
        let values: Vec<_> = (0..e.element_count())
            .into_par_iter()
            .map(|i| requests::element_values(e, v.state, i))
            .collect();
        if sel.cforce {
            let mut c = vec![[0.0; 3]; e.node_count()];
            crate::contact::coupling::nodal_forces(&v.state.contact, &mut c);
            point_data.push(("CFORCE", flat(&c)));
        }
        let mut cell_data: Vec<(&str, usize, Vec<f64>)> = Vec::new();
        if sel.stress {
            cell_data.push(("S", 6, values.iter().flat_map(|v| v.stress).collect()));
        }
        if sel.mises {
            cell_data.push(("MISES", 1, values.iter().map(|v| v.mises).collect()));
        }
        if sel.peeq {
            cell_data.push(("PEEQ", 1, values.iter().map(|v| v.peeq).collect()));
        }
        // Strains as S: 6 components, engineering shears; LE is E (small strain).
        let strain = || values.iter().flat_map(|v| v.strain).collect::<Vec<f64>>();
        if sel.strain {
            cell_data.push(("E", 6, strain()));
        }
        if sel.log_strain {
            cell_data.push(("LE", 6, strain()));
        }
        if sel.plastic_strain {
            cell_data.push((
                "PE",
                6,
                values.iter().flat_map(|v| v.plastic_strain).collect(),
            ));
        }
        let pf: Vec<Field> = point_data
            .iter()
            .map(|(n, d)| Field {
                name: n,
                components: 3,
                data: d,
            })
            .collect();
        let cf: Vec<Field> = cell_data
            .iter()
            .map(|(n, c, d)| Field {
                name: n,
                components: *c,
                data: d,
            })
            .collect();
        self.vtk.write_frame(v.time, &pf, &cf)?;
        Ok(())
    }

    fn flush(&mut self) -> Result<(), Error> {
        self.vtk.flush()
    }
}
