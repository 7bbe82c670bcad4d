//! Reading gridded tables from long-format CSV files.
//!
//! Long format: one header row naming the columns, one column per axis then one value column;
//! a full rectilinear grid, every combination of breakpoints present exactly once, rows sorted
//! lexicographically with the last axis varying fastest (the layout of the winged-cone
//! database and of most tool exports). Every problem is an error naming the file, the line and
//! the column.

use std::path::{Path, PathBuf};

use super::Scalar;
use super::table::{Axis, Extrapolation, Method, Table, TableDef, TableError};

/// Problems reading a table file.
#[derive(Debug, thiserror::Error)]
pub enum TableFileError {
    /// The file cannot be read.
    #[error("{file}: cannot read: {source}")]
    Io {
        /// The file.
        file: PathBuf,
        /// The cause.
        source: std::io::Error,
    },
    /// CSV syntax error.
    #[error("{file}: CSV error: {source}")]
    Csv {
        /// The file.
        file: PathBuf,
        /// The cause.
        source: csv::Error,
    },
    /// The header does not match the expected columns.
    #[error("{file}: header {found:?} does not match expected columns {expected:?}")]
    Header {
        /// The file.
        file: PathBuf,
        /// Found columns.
        found: Vec<String>,
        /// Expected columns.
        expected: Vec<String>,
    },
    /// A cell is not a finite number.
    #[error("{file}:{line}: column {column}: {text:?} is not a finite number")]
    Number {
        /// The file.
        file: PathBuf,
        /// 1-based line.
        line: usize,
        /// Column name.
        column: String,
        /// Cell text.
        text: String,
    },
    /// A row has the wrong number of cells.
    #[error("{file}:{line}: expected {expected} cells, found {found}")]
    RowLength {
        /// The file.
        file: PathBuf,
        /// 1-based line.
        line: usize,
        /// Expected count.
        expected: usize,
        /// Found count.
        found: usize,
    },
    /// The rows do not form a full grid in row-major order.
    #[error(
        "{file}:{line}: rows do not form a full grid sorted with the last axis fastest ({what})"
    )]
    Grid {
        /// The file.
        file: PathBuf,
        /// 1-based line where the inconsistency shows.
        line: usize,
        /// What is inconsistent.
        what: String,
    },
    /// The grid is not a valid table.
    #[error("{file}: {source}")]
    Table {
        /// The file.
        file: PathBuf,
        /// The cause.
        source: TableError,
    },
    /// Unsupported number of axes.
    #[error("{file}: {dims} axes; tables have 1 to 5")]
    Dimension {
        /// The file.
        file: PathBuf,
        /// Axes found.
        dims: usize,
    },
}

/// A table of any supported dimension, evaluated from a slice of coordinates.
#[derive(Debug, Clone, PartialEq)]
pub enum AnyTable {
    /// One axis.
    D1(Table<1>),
    /// Two axes.
    D2(Table<2>),
    /// Three axes.
    D3(Table<3>),
    /// Four axes.
    D4(Table<4>),
    /// Five axes.
    D5(Table<5>),
}

impl AnyTable {
    /// Number of axes.
    pub fn dims(&self) -> usize {
        match self {
            AnyTable::D1(_) => 1,
            AnyTable::D2(_) => 2,
            AnyTable::D3(_) => 3,
            AnyTable::D4(_) => 4,
            AnyTable::D5(_) => 5,
        }
    }

    /// Breakpoints of axis `k`, if it exists.
    pub fn breakpoints(&self, k: usize) -> Option<&[f64]> {
        match self {
            AnyTable::D1(t) => t.breakpoints(k),
            AnyTable::D2(t) => t.breakpoints(k),
            AnyTable::D3(t) => t.breakpoints(k),
            AnyTable::D4(t) => t.breakpoints(k),
            AnyTable::D5(t) => t.breakpoints(k),
        }
    }

    /// Interpolates at `x[..dims]` (allocation-free). `x` must hold at least `dims()`
    /// coordinates; extra ones are ignored.
    #[inline]
    pub fn eval<S: Scalar>(&self, x: &[S; 5]) -> Result<S, TableError> {
        match self {
            AnyTable::D1(t) => t.eval([x[0]]),
            AnyTable::D2(t) => t.eval([x[0], x[1]]),
            AnyTable::D3(t) => t.eval([x[0], x[1], x[2]]),
            AnyTable::D4(t) => t.eval([x[0], x[1], x[2], x[3]]),
            AnyTable::D5(t) => t.eval([x[0], x[1], x[2], x[3], x[4]]),
        }
    }

    /// As [`AnyTable::eval`] at the coordinates `coordinate(k)`, `k < dims()`: only those
    /// are computed (a caller that derives them from other quantities computes none for
    /// axes the table does not have).
    #[inline]
    pub fn eval_with<S: Scalar>(
        &self,
        mut coordinate: impl FnMut(usize) -> S,
    ) -> Result<S, TableError> {
        let mut c = |k| coordinate(k);
        match self {
            AnyTable::D1(t) => t.eval([c(0)]),
            AnyTable::D2(t) => t.eval([c(0), c(1)]),
            AnyTable::D3(t) => t.eval([c(0), c(1), c(2)]),
            AnyTable::D4(t) => t.eval([c(0), c(1), c(2), c(3)]),
            AnyTable::D5(t) => t.eval([c(0), c(1), c(2), c(3), c(4)]),
        }
    }
}

/// Reads a long-format CSV whose header must be exactly `axis_columns` then `value_column`.
/// `extrapolation` gives each axis' policy (same length as `axis_columns`).
pub fn read_long_csv(
    path: &Path,
    axis_columns: &[&str],
    value_column: &str,
    extrapolation: &[Extrapolation],
    method: Method,
) -> Result<AnyTable, TableFileError> {
    let file = path.to_path_buf();
    let dims = axis_columns.len();
    if dims == 0 || dims > 5 || extrapolation.len() != dims {
        return Err(TableFileError::Dimension { file, dims });
    }
    let text = std::fs::read_to_string(path).map_err(|source| TableFileError::Io {
        file: file.clone(),
        source,
    })?;
    let mut rdr = csv::ReaderBuilder::new()
        .has_headers(true)
        .flexible(true)
        .trim(csv::Trim::All)
        .from_reader(text.as_bytes());
    let header: Vec<String> = rdr
        .headers()
        .map_err(|source| TableFileError::Csv {
            file: file.clone(),
            source,
        })?
        .iter()
        .map(str::to_owned)
        .collect();
    let expected: Vec<String> = axis_columns
        .iter()
        .chain(std::iter::once(&value_column))
        .map(|s| s.to_string())
        .collect();
    if header != expected {
        return Err(TableFileError::Header {
            file,
            found: header,
            expected,
        });
    }
    let mut rows: Vec<Vec<f64>> = Vec::new();
    for (i, rec) in rdr.records().enumerate() {
        let line = i + 2;
        let rec = rec.map_err(|source| TableFileError::Csv {
            file: file.clone(),
            source,
        })?;
        if rec.len() != dims + 1 {
            return Err(TableFileError::RowLength {
                file,
                line,
                expected: dims + 1,
                found: rec.len(),
            });
        }
        let mut row = Vec::with_capacity(dims + 1);
        for (k, cell) in rec.iter().enumerate() {
            match cell.parse::<f64>() {
                Ok(v) if v.is_finite() => row.push(v),
                _ => {
                    return Err(TableFileError::Number {
                        file,
                        line,
                        column: expected[k].clone(),
                        text: cell.to_string(),
                    });
                }
            }
        }
        rows.push(row);
    }
    // Breakpoints: the distinct values of each axis column, sorted (the grid check below
    // confirms the rows are in row-major order over them).
    let bps: Vec<Vec<f64>> = (0..dims)
        .map(|k| {
            let mut col: Vec<f64> = rows.iter().map(|r| r[k]).collect();
            col.sort_by(f64::total_cmp);
            col.dedup();
            col
        })
        .collect();
    let n: usize = bps.iter().map(Vec::len).product();
    if n != rows.len() {
        return Err(TableFileError::Grid {
            file,
            line: rows.len() + 1,
            what: format!("{} rows for a {}-point grid", rows.len(), n),
        });
    }
    // Check each row is at its row-major position.
    let shape: Vec<usize> = bps.iter().map(Vec::len).collect();
    for (flat, row) in rows.iter().enumerate() {
        let mut rem = flat;
        for k in (0..dims).rev() {
            let idx = rem % shape[k];
            rem /= shape[k];
            if row[k] != bps[k][idx] {
                return Err(TableFileError::Grid {
                    file,
                    line: flat + 2,
                    what: format!(
                        "column {} is {}, expected {}",
                        expected[k], row[k], bps[k][idx]
                    ),
                });
            }
        }
    }
    let values: Vec<f64> = rows.iter().map(|r| r[dims]).collect();
    let axes: Vec<Axis> = bps
        .into_iter()
        .zip(axis_columns)
        .zip(extrapolation)
        .map(|((b, name), &e)| Axis::named(name, b, e))
        .collect();
    let name = Some(value_column.to_string());
    let build = |r: Result<AnyTable, TableError>| {
        r.map_err(|source| TableFileError::Table {
            file: path.to_path_buf(),
            source,
        })
    };
    let mut it = axes.into_iter();
    let mut next = || {
        it.next()
            .unwrap_or_else(|| Axis::unnamed(vec![], Extrapolation::Error))
    };
    build(match dims {
        1 => Table::new(TableDef {
            name,
            axes: [next()],
            values,
            method,
        })
        .map(AnyTable::D1),
        2 => Table::new(TableDef {
            name,
            axes: [next(), next()],
            values,
            method,
        })
        .map(AnyTable::D2),
        3 => Table::new(TableDef {
            name,
            axes: [next(), next(), next()],
            values,
            method,
        })
        .map(AnyTable::D3),
        4 => Table::new(TableDef {
            name,
            axes: [next(), next(), next(), next()],
            values,
            method,
        })
        .map(AnyTable::D4),
        _ => Table::new(TableDef {
            name,
            axes: [next(), next(), next(), next(), next()],
            values,
            method,
        })
        .map(AnyTable::D5),
    })
}
