//! A run's numeric CSV files (`metrics.csv`, `eval_curve.csv`) read back by column name: the one reader
//! behind a run's curves, the comparison's tables, the lever curves and a shipped policy's budget. What
//! it cannot read is named by file, line and column.

use std::path::Path;

use crate::{Error, Result};

/// A CSV file of numbers under a header line: the run directory's formats (docs/design.md).
pub struct RunCsv {
    file: String,
    header: Vec<String>,
    rows: Vec<Vec<f64>>,
}

impl RunCsv {
    /// Reads `path`; blank lines are skipped, every other line must hold the header's count of numbers
    /// (`NaN` is a number: an update where no episode ended has no MPJPE).
    pub fn read(path: &Path) -> Result<RunCsv> {
        let file = path.display().to_string();
        let text = std::fs::read_to_string(path).map_err(|e| Error::io(path, e))?;
        let mut lines = text
            .lines()
            .enumerate()
            .filter(|(_, l)| !l.trim().is_empty());
        let header: Vec<String> = match lines.next() {
            Some((_, h)) => h.split(',').map(str::to_string).collect(),
            None => {
                return Err(Error::Parse {
                    file,
                    msg: "empty: no header line".into(),
                })
            }
        };
        let mut rows = Vec::new();
        for (i, line) in lines {
            let values: Vec<&str> = line.split(',').collect();
            if values.len() != header.len() {
                return Err(Error::Parse {
                    file,
                    msg: format!(
                        "line {}: {} values under a header of {}",
                        i + 1,
                        values.len(),
                        header.len()
                    ),
                });
            }
            let row = values
                .iter()
                .zip(&header)
                .map(|(v, name)| {
                    v.trim().parse::<f64>().map_err(|_| Error::Parse {
                        file: file.clone(),
                        msg: format!("line {}: column `{name}` is `{v}`, not a number", i + 1),
                    })
                })
                .collect::<Result<Vec<f64>>>()?;
            rows.push(row);
        }
        Ok(RunCsv { file, header, rows })
    }

    /// The index of column `name`, or an error naming it and the file.
    pub fn column(&self, name: &str) -> Result<usize> {
        self.optional_column(name).ok_or_else(|| Error::Parse {
            file: self.file.clone(),
            msg: format!("no column `{name}`"),
        })
    }

    /// The index of a column that older files lack.
    pub fn optional_column(&self, name: &str) -> Option<usize> {
        self.header.iter().position(|h| h == name)
    }

    /// The rows below the header, each with one value per column.
    pub fn rows(&self) -> &[Vec<f64>] {
        &self.rows
    }
}
