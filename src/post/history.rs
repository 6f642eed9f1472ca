//! A history CSV written by `output::history::CsvSeries` (`time,<columns...>`, numbers in
//! Rust's `{:e}` format, `NaN` for no value) read back column by column: the one reader of
//! the post-processors and plots.

use super::spectrum::SignalError;
use crate::error::{DeckError, Error};
use crate::model::Origin;
use std::path::{Path, PathBuf};

/// A history CSV read back (`time,<col1>,...`, see `output::history`), column by column.
#[derive(Clone, Debug, PartialEq)]
pub struct History {
    pub path: PathBuf,
    /// Column names without `time`.
    pub columns: Vec<String>,
    pub time: Vec<f64>,
    /// `values[c][row]` for column `columns[c]`.
    pub values: Vec<Vec<f64>>,
}

impl History {
    pub fn read(path: &Path) -> Result<History, Error> {
        let file = std::fs::File::open(path)
            .map_err(|e| Error::io(format!("reading {}", path.display()), e))?;
        let mut reader = csv::ReaderBuilder::new()
            .has_headers(true)
            .from_reader(std::io::BufReader::new(file));
        let csv_error = |line: usize, e: csv::Error| csv_error_msg(path, line, e.to_string());
        let header = reader.headers().map_err(|e| csv_error(1, e))?.clone();
        if header.get(0) != Some("time") {
            return Err(csv_error_msg(path, 1, "the first column must be `time`"));
        }
        let columns: Vec<String> = header.iter().skip(1).map(str::to_string).collect();
        let mut time = Vec::new();
        let mut values = vec![Vec::new(); columns.len()];
        let mut record = csv::ByteRecord::new();
        let mut line = 1;
        loop {
            line += 1;
            match reader.read_byte_record(&mut record) {
                Ok(false) => break,
                Ok(true) => {}
                Err(e) => return Err(csv_error(line, e)),
            }
            let mut fields = record.iter().map(parse_value);
            time.push(fields.next().flatten().ok_or_else(|| bad_row(path, line))?);
            for column in &mut values {
                column.push(fields.next().flatten().ok_or_else(|| bad_row(path, line))?);
            }
        }
        Ok(History {
            path: path.to_path_buf(),
            columns,
            time,
            values,
        })
    }

    /// Indices of the columns `specs` select: an exact name, else every column starting with
    /// it. Order follows `specs`, then the file; a column is selected once.
    pub fn select(&self, specs: &[String]) -> Result<Vec<usize>, Error> {
        let mut selected = Vec::new();
        for spec in specs {
            let exact = self.columns.iter().position(|c| c == spec);
            let matches: Vec<usize> = match exact {
                Some(i) => vec![i],
                None => (0..self.columns.len())
                    .filter(|&i| self.columns[i].starts_with(spec.as_str()))
                    .collect(),
            };
            if matches.is_empty() {
                return Err(csv_error_msg(
                    &self.path,
                    1,
                    format!(
                        "no column `{spec}` (nor one starting with it); available columns: {}",
                        self.columns.join(", ")
                    ),
                ));
            }
            for i in matches {
                if !selected.contains(&i) {
                    selected.push(i);
                }
            }
        }
        Ok(selected)
    }

    /// The values of the column named exactly `name`.
    pub fn column(&self, name: &str) -> Result<&[f64], SignalError> {
        match self.columns.iter().position(|c| c == name) {
            Some(i) => Ok(&self.values[i]),
            None => Err(SignalError(format!(
                "no column `{name}` in the history (columns: {})",
                self.columns.join(", ")
            ))),
        }
    }

    /// The (time, value) pairs of column `c`.
    pub fn points(&self, c: usize) -> Vec<(f64, f64)> {
        self.time
            .iter()
            .copied()
            .zip(self.values[c].iter().copied())
            .collect()
    }
}

fn parse_value(field: &[u8]) -> Option<f64> {
    std::str::from_utf8(field).ok()?.trim().parse().ok()
}

fn csv_error_msg(path: &Path, line: usize, message: impl Into<String>) -> Error {
    let origin = Origin {
        file: path.display().to_string(),
        line,
    };
    DeckError::new(origin, None, message).into()
}

fn bad_row(path: &Path, line: usize) -> Error {
    csv_error_msg(path, line, "expected a number in every field")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn history_csv_round_trip() {
        let dir = std::env::temp_dir().join(format!("railfe-post-history-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("history.csv");
        let columns = vec!["U2:N1".to_string(), "CFN:WHEEL,RAIL".to_string()];
        let mut series = crate::output::history::CsvSeries::create(&path, columns.clone()).unwrap();
        series.write_row(0.0, &[1.5e-3, -2.0]).unwrap();
        series.write_row(1e-4, &[f64::NAN, 3.25e5]).unwrap();
        series.flush().unwrap();
        drop(series);
        let h = History::read(&path).unwrap();
        assert_eq!(h.columns, columns);
        assert_eq!(h.time, vec![0.0, 1e-4]);
        assert_eq!(h.column("CFN:WHEEL,RAIL").unwrap(), &[-2.0, 3.25e5]);
        assert!(h.column("U2:N1").unwrap()[1].is_nan());
        assert!(h.column("nope").is_err());
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
