//! Deck builders and result readers shared by the solver tests.
#![allow(dead_code)]

use railfe::run::{self as solver, RunOptions, RunOutcome};
use std::path::{Path, PathBuf};

pub mod golden;

/// A structured block of hexahedra (see `railfe::mesh::block`).
pub fn hex_grid(etype: &str, n: [usize; 3], l: [f64; 3]) -> String {
    railfe::mesh::block::hex_block(etype, n, l)
}

pub const STEEL: &str = "*Material, name=STEEL\n*Density\n7800.\n*Elastic\n2.1e11, 0.3\n";

/// A fresh output directory under the target dir.
pub fn out_dir(name: &str) -> PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join(name);
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// Write `deck` to `<dir>/<job>.inp`, read it and run it.
pub fn run_deck(deck: &str, dir: &Path, job: &str, threads: usize) -> RunOutcome {
    let path = dir.join(format!("{job}.inp"));
    std::fs::write(&path, deck).unwrap();
    let model = railfe::deck::read(&path).unwrap_or_else(|e| panic!("deck error: {e}"));
    let mut opts = RunOptions::new(dir.to_path_buf(), job);
    opts.threads = threads;
    opts.quiet = true;
    let out = solver::run(model, &opts).unwrap_or_else(|e| panic!("run error: {e}"));
    golden::check(deck, &out.summary);
    out
}

/// history.csv (or energy.csv) as a header and rows of numbers.
pub struct Table {
    pub header: Vec<String>,
    pub rows: Vec<Vec<f64>>,
}

impl Table {
    pub fn read(path: &Path) -> Table {
        let text = std::fs::read_to_string(path).unwrap();
        let mut lines = text.lines();
        let header = split_csv(lines.next().unwrap());
        let rows = lines
            .filter(|l| !l.trim().is_empty())
            .map(|l| {
                split_csv(l)
                    .iter()
                    .map(|v| v.parse::<f64>().unwrap_or(f64::NAN))
                    .collect()
            })
            .collect();
        Table { header, rows }
    }

    pub fn column(&self, name: &str) -> Vec<f64> {
        let i = self
            .header
            .iter()
            .position(|h| h == name)
            .unwrap_or_else(|| panic!("no column {name} in {:?}", self.header));
        self.rows.iter().map(|r| r[i]).collect()
    }

    pub fn time(&self) -> Vec<f64> {
        self.column("time")
    }
}

fn split_csv(line: &str) -> Vec<String> {
    let mut out = Vec::new();
    let mut cur = String::new();
    let mut quoted = false;
    for ch in line.chars() {
        match ch {
            '"' => quoted = !quoted,
            ',' if !quoted => out.push(std::mem::take(&mut cur)),
            c => cur.push(c),
        }
    }
    out.push(cur);
    out
}

/// Times at which `y` crosses zero (linear interpolation between samples), any direction.
pub fn zero_crossings(t: &[f64], y: &[f64]) -> Vec<f64> {
    let mut z = Vec::new();
    for i in 1..y.len() {
        if (y[i - 1] < 0.0 && y[i] >= 0.0) || (y[i - 1] > 0.0 && y[i] <= 0.0) {
            let f = y[i - 1] / (y[i - 1] - y[i]);
            z.push(t[i - 1] + f * (t[i] - t[i - 1]));
        }
    }
    z
}

/// Amplitude of the component of y(t) at frequency f over the samples in [a, b] (Hann
/// window, so a slowly decaying transient at another frequency leaks little; exact for a
/// sinusoid with a whole number of periods in the window).
pub fn amplitude_at(t: &[f64], y: &[f64], f: f64, a: f64, b: f64) -> f64 {
    let idx: Vec<usize> = (0..t.len()).filter(|&i| t[i] >= a && t[i] < b).collect();
    let n = idx.len() as f64;
    let mean = idx.iter().map(|&i| y[i]).sum::<f64>() / n;
    let (mut re, mut im, mut wsum) = (0.0, 0.0, 0.0);
    for (k, &i) in idx.iter().enumerate() {
        let w = 0.5 - 0.5 * (2.0 * std::f64::consts::PI * k as f64 / n).cos();
        let phase = 2.0 * std::f64::consts::PI * f * t[i];
        re += w * (y[i] - mean) * phase.cos();
        im += w * (y[i] - mean) * phase.sin();
        wsum += w;
    }
    2.0 * (re * re + im * im).sqrt() / wsum
}
