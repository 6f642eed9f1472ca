//! Results written while a step runs: VTK frames and .pvd, history and energy CSV, the
//! status file and progress, the summary JSON. Every file is written atomically
//! (temporary file + rename) so an aborted run keeps what was written; the CSV streams are
//! the exception that proves the rule: they only ever grow by whole rows (see `history`).

pub mod beam_profiles;
pub mod envelope;
pub mod frame_data;
pub mod history;
pub mod lock;
pub mod messages;
pub mod modes;
pub mod observers;
pub mod parts;
pub mod peaks;
pub mod requests;
pub mod status;
pub mod summary;
pub mod vtk;

use crate::error::Error;
use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

/// The temporary sibling `<file>.tmp` a file is written to before it is renamed into place.
pub(crate) fn temporary_path(path: &Path) -> PathBuf {
    let mut name = path.file_name().unwrap_or_default().to_os_string();
    name.push(".tmp");
    path.with_file_name(name)
}

/// Write `path` through `<path>.tmp` and a rename, so a reader (or an aborted run) sees
/// either the previous complete file or the new complete one, never a half-written one.
/// No fsync: the rename protects against a killed process, which is what we guard against;
/// surviving a power cut is not worth the cost of a sync per frame.
pub(crate) fn write_atomically(
    path: &Path,
    write: impl FnOnce(&mut BufWriter<File>) -> std::io::Result<()>,
) -> Result<(), Error> {
    let tmp = temporary_path(path);
    let result = File::create(&tmp).and_then(|file| {
        let mut writer = BufWriter::new(file);
        write(&mut writer)?;
        writer.flush()
    });
    let result = result.and_then(|()| std::fs::rename(&tmp, path));
    result.map_err(|e| {
        // Best effort: do not leave a stale temporary behind; the original error is what matters.
        let _ = std::fs::remove_file(&tmp);
        Error::io(format!("writing {}", path.display()), e)
    })
}

/// An `std::io::Error` for a problem that is not the operating system's (bad arguments, a
/// library's own error), so that it travels in [`Error::Io`] with its context.
pub(crate) fn other_error(message: impl std::fmt::Display) -> std::io::Error {
    std::io::Error::other(message.to_string())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn atomic_write_replaces_file_and_leaves_no_temporary() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("a.txt");
        write_atomically(&path, |w| w.write_all(b"first")).unwrap();
        write_atomically(&path, |w| w.write_all(b"second")).unwrap();
        assert_eq!(std::fs::read_to_string(&path).unwrap(), "second");
        assert!(!temporary_path(&path).exists());
    }

    #[test]
    fn failed_atomic_write_keeps_previous_file() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("a.txt");
        write_atomically(&path, |w| w.write_all(b"complete")).unwrap();
        let err = write_atomically(&path, |w| {
            w.write_all(b"half")?;
            Err(other_error("simulated failure"))
        })
        .unwrap_err();
        assert!(err.to_string().contains("simulated failure"), "{err}");
        assert_eq!(std::fs::read_to_string(&path).unwrap(), "complete");
        assert!(!temporary_path(&path).exists());
    }
}

/// Where the output files stood at a restart point.
#[derive(Clone, Debug, Default, serde::Serialize, serde::Deserialize)]
pub struct OutputMarks {
    /// Byte lengths of `history.csv` and `energy.csv` (whole rows, flushed).
    pub history_bytes: u64,
    pub energy_bytes: u64,
    /// The history columns' running peaks (the summary's): name and (max, time of max,
    /// min, time of min). Plain numbers: `ColumnStats` reads JSON nulls, which bincode
    /// cannot carry.
    pub history_stats: Vec<(String, [f64; 4])>,
    /// (time, file name) of every frame written, in order (the `.pvd` listing).
    pub frames: Vec<(f64, String)>,
    /// The envelope's frames and the running maxima of the current step.
    #[serde(default)]
    pub envelope: envelope::EnvelopeMarks,
}
