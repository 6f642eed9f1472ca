//! Output of a `*Frequency` step: the frequency table and the mode shapes.
//!
//! - `<dir>/frequencies.csv`: `mode,frequency_hz,participation_x,participation_y,
//!   participation_z,effective_mass_x,effective_mass_y,effective_mass_z`, one row per mode
//!   (modes mass-normalised, so the effective mass is the participation factor squared).
//! - `<dir>/<job>_mode_0001.vtu`, ...: one VTK frame per mode on the model's mesh, point
//!   arrays `MODE` (translations) and `MODE_ROT` (rotations, zero at nodes without them),
//!   and the cells' `PART` and `SET_<name>` arrays as in the run's frames.
//! - `<dir>/<job>_modes.pvd`: the collection; the timestep of mode k is k (not its
//!   frequency: repeated frequencies of symmetric structures would collide), so ParaView's
//!   time slider steps through the modes; the frequency is in the table and in each frame's
//!   `FREQUENCY` field (one value per point, constant).

use super::parts::CellGroups;
use super::vtk::{Field, VtkSeries};
use super::{other_error, write_atomically};
use crate::engine::Mesh;
use crate::error::Error;
use std::io::Write;
use std::path::{Path, PathBuf};

/// The modes of a `*Frequency` step as the writer needs them.
pub struct ModeTable<'a> {
    /// Natural frequencies in Hz, ascending.
    pub frequencies: &'a [f64],
    /// Per mode, translation and rotation of every model node.
    pub shapes: &'a [Vec<[f64; 3]>],
    pub rotations: &'a [Vec<[f64; 3]>],
    /// Participation factors and effective masses in x, y, z.
    pub participation: &'a [[f64; 3]],
    pub effective_mass: &'a [[f64; 3]],
}

/// Write the frequency table, one frame per mode and their collection, the cells tagged
/// with `groups` (`CellGroups::of` the model). Returns the paths written: the table, the
/// frames in mode order, then the collection.
pub fn write_modes(
    dir: &Path,
    job: &str,
    mesh: &Mesh,
    groups: CellGroups,
    modes: &ModeTable,
) -> Result<Vec<PathBuf>, Error> {
    std::fs::create_dir_all(dir)
        .map_err(|e| Error::io(format!("creating output directory {}", dir.display()), e))?;
    let mut written = vec![write_table(dir, modes)?];

    // The series writes <job>_mode_NNNNN.vtu (numbered from 0) and its own .pvd; frames are
    // renamed to the mode numbers and the collection rewritten below.
    let series_job = format!("{job}_mode");
    let mut frame_mesh = super::vtk::Mesh::of(mesh);
    frame_mesh.groups = groups;
    let mut series = VtkSeries::new(dir, &series_job, frame_mesh)?;
    let n_points = mesh.node_count();
    let mut frames = Vec::new();
    for (k, (shape, rotation)) in modes.shapes.iter().zip(modes.rotations).enumerate() {
        let flat = |v: &[[f64; 3]]| -> Vec<f64> { v.iter().flatten().copied().collect() };
        let (u, r) = (flat(shape), flat(rotation));
        let f = vec![modes.frequencies[k]; n_points];
        let fields = [
            Field {
                name: "MODE",
                components: 3,
                data: &u,
            },
            Field {
                name: "MODE_ROT",
                components: 3,
                data: &r,
            },
            Field {
                name: "FREQUENCY",
                components: 1,
                data: &f,
            },
        ];
        let path = series.write_frame((k + 1) as f64, &fields, &[])?;
        let name = format!("{job}_mode_{:04}.vtu", k + 1);
        let target = dir.join(&name);
        std::fs::rename(&path, &target)
            .map_err(|e| Error::io(format!("renaming {}", path.display()), e))?;
        frames.push(name);
        written.push(target);
    }
    let stale = series.pvd_path();
    if stale.exists() {
        std::fs::remove_file(&stale)
            .map_err(|e| Error::io(format!("removing {}", stale.display()), e))?;
    }
    let pvd = dir.join(format!("{job}_modes.pvd"));
    write_atomically(&pvd, |w| w.write_all(collection(&frames).as_bytes()))?;
    written.push(pvd);
    Ok(written)
}

fn write_table(dir: &Path, modes: &ModeTable) -> Result<PathBuf, Error> {
    let path = dir.join("frequencies.csv");
    let n = modes.frequencies.len();
    if modes.participation.len() != n || modes.effective_mass.len() != n {
        return Err(Error::io(
            format!("writing {}", path.display()),
            other_error("modes have inconsistent lengths"),
        ));
    }
    write_atomically(&path, |w| {
        writeln!(
            w,
            "mode,frequency_hz,participation_x,participation_y,participation_z,effective_mass_x,effective_mass_y,effective_mass_z"
        )?;
        for k in 0..n {
            let (p, m) = (modes.participation[k], modes.effective_mass[k]);
            writeln!(
                w,
                "{},{:e},{:e},{:e},{:e},{:e},{:e},{:e}",
                k + 1,
                modes.frequencies[k],
                p[0],
                p[1],
                p[2],
                m[0],
                m[1],
                m[2]
            )?;
        }
        Ok(())
    })?;
    Ok(path)
}

/// ParaView collection of the mode frames, timestep k for mode k.
fn collection(frames: &[String]) -> String {
    let mut s = String::from(
        "<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"0.1\" byte_order=\"LittleEndian\">\n  <Collection>\n",
    );
    for (k, name) in frames.iter().enumerate() {
        let name = name
            .replace('&', "&amp;")
            .replace('"', "&quot;")
            .replace('<', "&lt;")
            .replace('>', "&gt;");
        s += &format!(
            "    <DataSet timestep=\"{}\" group=\"\" part=\"0\" file=\"{name}\"/>\n",
            k + 1
        );
    }
    s += "  </Collection>\n</VTKFile>\n";
    s
}
