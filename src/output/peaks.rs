//! A frame at the peak of each `reduce=MAX` history column (`MISES:max(JOINTBAR)`, ...):
//! `<job>_peak_<column>.vtu`, listed with its time in `<job>_peaks.pvd`. The field frames
//! come every few milliseconds and miss a short impact's peak; the history samples far
//! more often and holds it. When a MAX column reaches a new maximum at a history sample
//! (the rule of the summary's peaks: a larger value, ties keep the earlier time, NaN
//! ignored), the state's field output is copied into that column's buffer (allocated at
//! the start, so the time loop allocates nothing); at each step's end, and at each
//! restart point, the columns whose peak moved are written. The frame is therefore the
//! state at the time summary.json gives as the column's `time_of_max`, and its cells hold
//! the very values the history reduced (same element output at the same state).
//!
//! With `run --beam-profiles` the beams' solids of each peak frame are beside it
//! (`<job>_peak_<column>_profiles.vtu`, in `<job>_peaks_profiles.pvd`).
//!
//! The arrays are those of any step's `*Output, field` (the union), with `PART` and
//! `SET_` as every frame; no field output, no peak frames. Memory: one frame's nodal arrays
//! and element values (160 bytes per element) per MAX column: 0.5 MB a column on the
//! default 2D track, 13 MB on the 3D joint's CI case and 58 MB on its default model (U and
//! the element values; 4 MAX columns there). Time: one element output pass per new
//! maximum, as one envelope sample.

use super::beam_profiles::ProfileMesh;
use super::frame_data::{self, FrameData};
use super::observers::View;
use super::requests::{Column, FieldSelection, Source};
use super::vtk::{Mesh, VtkSeries};
use crate::engine::Engine;
use crate::error::Error;
use crate::model::Reduce;
use std::path::{Path, PathBuf};

/// One MAX column's peak so far.
struct Peak {
    /// Index of the column in the history row.
    column: usize,
    /// `<job>_peak_<column>.vtu`.
    file: String,
    max: f64,
    data: FrameData,
    /// A new peak since the last write.
    dirty: bool,
}

/// The peak frames of a run.
pub struct PeakFrames {
    series: VtkSeries,
    peaks: Vec<Peak>,
    structure: Vec<bool>,
    /// With `--beam-profiles`: the beams' solids and `<job>_peaks_profiles.pvd`, one
    /// `<job>_peak_<column>_profiles.vtu` beside each peak frame.
    profiles: Option<(ProfileMesh, VtkSeries)>,
}

/// The frame file of `column`: its name with every character outside letters, digits,
/// `-` and `.` made `_` (`MISES:max(JOINTBAR)` -> `<job>_peak_MISES_max_JOINTBAR.vtu`).
pub fn file_name(job: &str, column: &str) -> String {
    let name: String = column
        .chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || c == '-' || c == '.' {
                c
            } else {
                '_'
            }
        })
        .collect();
    format!("{job}_peak_{}.vtu", name.trim_matches('_'))
}

/// The beams' solids beside the peak frame `file`: `<...>_profiles.vtu`.
fn profile_file(file: &str) -> String {
    format!("{}_profiles.vtu", file.trim_end_matches(".vtu"))
}

impl PeakFrames {
    /// Peak frames for the MAX columns among `columns`, with the arrays of `selection`
    /// (and the beams' solids beside them with `profile`); None when there is no such
    /// column or nothing is selected.
    pub fn create(
        dir: &Path,
        job: &str,
        engine: &Engine,
        mesh: Mesh,
        columns: &[Column],
        selection: &FieldSelection,
        profile: Option<ProfileMesh>,
    ) -> Result<Option<Self>, Error> {
        if *selection == FieldSelection::default() {
            return Ok(None);
        }
        let mut files: Vec<String> = Vec::new();
        let mut peaks = Vec::new();
        for (k, c) in columns.iter().enumerate() {
            let max = matches!(
                c.source,
                Source::NodeReduce {
                    reduce: Reduce::Max,
                    ..
                } | Source::ElementReduce {
                    reduce: Reduce::Max,
                    ..
                }
            );
            if !max {
                continue;
            }
            let mut file = file_name(job, &c.name);
            if files.contains(&file) {
                // Two names that differ only in punctuation: number the later one.
                file = file.replace(".vtu", &format!("_{k}.vtu"));
            }
            files.push(file.clone());
            peaks.push(Peak {
                column: k,
                file,
                max: f64::NEG_INFINITY,
                data: FrameData::new(selection, engine, profile.is_some()),
                dirty: false,
            });
        }
        if peaks.is_empty() {
            return Ok(None);
        }
        let profiles = match profile.filter(|p| !p.cell_element.is_empty()) {
            Some(p) => {
                let series = VtkSeries::new(dir, &format!("{job}_peaks_profiles"), p.mesh.clone())?;
                Some((p, series))
            }
            None => None,
        };
        Ok(Some(PeakFrames {
            series: VtkSeries::new(dir, &format!("{job}_peaks"), mesh)?,
            peaks,
            structure: frame_data::structure_nodes(engine),
            profiles,
        }))
    }

    /// A history sample: `row` is the history's values at the state `v`.
    pub fn sample(&mut self, v: &View, row: &[f64]) {
        let mut captured: Option<usize> = None;
        for k in 0..self.peaks.len() {
            let value = row[self.peaks[k].column];
            // A larger value only: NaN compares false, a tie keeps the earlier time.
            let higher = value > self.peaks[k].max;
            if !higher {
                continue;
            }
            // One capture per sample, copied to the other columns peaking at it.
            match captured {
                None => self.peaks[k].data.capture(v),
                Some(first) => {
                    let (a, b) = self.peaks.split_at_mut(k);
                    b[0].data.copy_from(&a[first].data);
                }
            }
            captured.get_or_insert(k);
            let p = &mut self.peaks[k];
            p.max = value;
            p.dirty = true;
        }
    }

    /// Write the frames of the columns whose peak moved since the last write.
    pub fn write(&mut self) -> Result<(), Error> {
        if !self.peaks.iter().any(|p| p.dirty) {
            return Ok(());
        }
        for p in self.peaks.iter_mut().filter(|p| p.dirty) {
            let (points, cells) = p.data.arrays(&self.structure);
            let (pf, cf) = (frame_data::fields(&points), frame_data::fields(&cells));
            self.series
                .write_named_frame(&p.file, p.data.time, &pf, &cf)?;
            if let Some((profile, series)) = self.profiles.as_mut() {
                let (points, cells) = profile.arrays(&points, &cells, &p.data, &self.structure);
                let (pf, cf) = (frame_data::fields(&points), frame_data::fields(&cells));
                series.write_named_frame(&profile_file(&p.file), p.data.time, &pf, &cf)?;
            }
            p.dirty = false;
        }
        self.relist()
    }

    /// The .pvds list the columns in their order, however their peaks came (so that a
    /// restarted run's listing is the uninterrupted one's).
    fn relist(&mut self) -> Result<(), Error> {
        let listed: Vec<(f64, String)> = self
            .peaks
            .iter()
            .filter(|p| p.max.is_finite())
            .map(|p| (p.data.time, p.file.clone()))
            .collect();
        if listed.is_empty() {
            return Ok(());
        }
        if let Some((_, series)) = self.profiles.as_mut() {
            let files = listed.iter().map(|(t, f)| (*t, profile_file(f))).collect();
            series.resume(files)?;
        }
        self.series.resume(listed)
    }

    /// Continue from a restart point: the peaks so far are the history's (`stats`, each
    /// column's (name, [max, time of max, ...])); their frames were written with the point.
    pub fn resume(&mut self, stats: &[(String, [f64; 4])]) -> Result<(), Error> {
        for p in &mut self.peaks {
            if let Some((_, [max, time, ..])) = stats.get(p.column) {
                if max.is_finite() {
                    p.max = *max;
                    p.data.time = *time;
                }
            }
        }
        self.relist()
    }

    /// `<job>_peaks.pvd`, once a peak frame is written.
    pub fn pvd_path(&self) -> Option<PathBuf> {
        (self.series.frame_count() > 0).then(|| self.series.pvd_path())
    }
}

#[cfg(test)]
mod tests {
    use super::file_name;

    #[test]
    fn the_frame_is_named_after_its_column() {
        assert_eq!(
            file_name("job", "MISES:max(JOINTBAR)"),
            "job_peak_MISES_max_JOINTBAR.vtu"
        );
        assert_eq!(
            file_name("j", "U2:max(Rail-1.TOP)"),
            "j_peak_U2_max_Rail-1.TOP.vtu"
        );
    }
}
