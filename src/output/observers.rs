//! The observers of a run: they see the engine's mesh description and the state at an
//! output time, and write files. They never drive the solution.
//!
//! - [`HistoryObserver`]: `history.csv` (the requested columns) and `energy.csv`.
//! - [`FrameObserver`]: the VTK frames and their `.pvd`.
//!
//! The run decides when each is due (its output schedules) and calls
//! [`Observer::observe`] with a [`View`] of the state at t_n.

use super::beam_profiles::BeamProfiles;
use super::frame_data::{fields, structure_nodes, FrameData};
use super::history::{ColumnStats, CsvSeries};
use super::parts::CellGroups;
use super::requests::{self, Column, FieldSelection};
use super::vtk::{Mesh, VtkSeries};
use crate::energy::Energy;
use crate::engine::Engine;
use crate::error::Error;
use crate::model::Model;
use crate::state::State;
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

    /// The values of the last row written (one per column).
    pub fn row(&self) -> &[f64] {
        &self.row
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

/// The VTK frames of a run and their collection, and beside them the beams drawn with
/// their sections when asked for ([`BeamProfiles`]).
pub struct FrameObserver {
    vtk: VtkSeries,
    /// What the current step's field output asks for.
    pub selection: FieldSelection,
    /// The arrays of the frame being written (remade when the selection changes).
    data: Option<FrameData>,
    /// The nodes of the deformable structure ([`structure_nodes`]), found at the first
    /// frame; None before it.
    structure: Option<Vec<bool>>,
    profiles: Option<BeamProfiles>,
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
            data: None,
            structure: None,
            profiles: None,
        })
    }

    /// Draw the beams of `model` with their sections beside every frame
    /// (`<job>_profiles_NNNNN.vtu`); nothing when it has no beams.
    pub fn with_profiles(
        mut self,
        dir: &Path,
        job: &str,
        engine: &Engine,
        model: &Model,
        mesh: &Mesh,
    ) -> Result<Self, Error> {
        self.profiles = BeamProfiles::create(dir, job, engine, model, mesh)?;
        Ok(self)
    }

    pub fn pvd_path(&self) -> PathBuf {
        self.vtk.pvd_path()
    }

    /// `<job>_profiles.pvd`, when the beams are drawn.
    pub fn profiles_pvd_path(&self) -> Option<PathBuf> {
        self.profiles.as_ref().map(|p| p.pvd_path())
    }

    /// Continue numbering after a restart point's frames.
    pub fn resume(&mut self, job: &str, frames: Vec<(f64, String)>) -> Result<(), Error> {
        if let Some(p) = self.profiles.as_mut() {
            p.resume(job, &frames)?;
        }
        self.vtk.resume(frames)
    }

    pub fn frames(&self) -> &[(f64, String)] {
        self.vtk.frames()
    }
}

impl Observer for FrameObserver {
    fn observe(&mut self, v: &View) -> Result<(), Error> {
        let motion = self.profiles.is_some();
        let data = match &mut self.data {
            Some(d) if d.selection == self.selection => d,
            slot => slot.insert(FrameData::new(&self.selection, v.engine, motion)),
        };
        data.capture(v);
        let structure = self
            .structure
            .get_or_insert_with(|| structure_nodes(v.engine));
        let (points, cells) = data.arrays(structure);
        self.vtk
            .write_frame(v.time, &fields(&points), &fields(&cells))?;
        if let Some(p) = self.profiles.as_mut() {
            p.write_frame(&points, &cells, data, structure)?;
        }
        Ok(())
    }

    fn flush(&mut self) -> Result<(), Error> {
        if let Some(p) = self.profiles.as_mut() {
            p.flush()?;
        }
        self.vtk.flush()
    }
}
