//! User-tabulated atmosphere from CSV.
//!
//! Columns (header names, any order): `altitude_m`, `temperature_K`, `pressure_Pa`,
//! `density_kg_m3`, and optionally `speed_of_sound_m_s`. Other columns are an error (a typo
//! must not silently drop data). Rows: altitude strictly increasing, every value finite,
//! temperature, pressure, density (and speed of sound) positive; at least two rows.
//! Fields are trimmed of surrounding blanks; lines starting with `#` are comments.
//!
//! Interpolation between rows: linear in T (and in a, when given), linear in ln p and ln ρ
//! (exact for an isothermal layer, where both are exponential). Without a speed-of-sound column
//! a = √(γ p/ρ), γ = 1.4 (ideal diatomic gas). μ by Sutherland's law at T; M = ρ R* T/p.
//! Outside the first..last altitude the [`OutOfRange`] policy applies.
//!
//! The interpolation is lvsim's table module ([`crate::math::table`], linear, one axis per
//! column); the range policy is applied before the lookup, so the tables' own extrapolation is
//! never reached (they clamp).

use super::{
    Atmosphere, AtmosphereError, AtmosphereInput, AtmosphereState, GAMMA_AIR, OutOfRange, R_STAR,
    apply_range, sutherland_viscosity,
};
use crate::math::Scalar;
use crate::math::table::{Axis, Extrapolation, Method, Table1};
use std::path::Path;

/// Errors loading a tabulated atmosphere. `file` is the path (or the name given to
/// [`TabulatedAtmosphere::from_csv_reader`]); `line` is 1-based, header = line 1.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum TableError {
    /// The file could not be opened or read.
    #[error("{file}: cannot read: {message}")]
    Io {
        /// File.
        file: String,
        /// The I/O error's text.
        message: String,
    },
    /// Malformed CSV (e.g. a row with a different number of fields).
    #[error("{file}:{line}: malformed CSV: {message}")]
    Csv {
        /// File.
        file: String,
        /// Line (0 if unknown).
        line: u64,
        /// The parser's text.
        message: String,
    },
    /// A required column is absent from the header.
    #[error("{file}:1: missing required column `{column}`")]
    MissingColumn {
        /// File.
        file: String,
        /// Column name.
        column: &'static str,
    },
    /// A header name is not one of the known columns (or is repeated).
    #[error(
        "{file}:1: unexpected column `{column}` (known: altitude_m, temperature_K, pressure_Pa, density_kg_m3, speed_of_sound_m_s; each once)"
    )]
    UnexpectedColumn {
        /// File.
        file: String,
        /// The header name.
        column: String,
    },
    /// A field is not a number.
    #[error("{file}:{line}: column `{column}`: `{text}` is not a number")]
    NotANumber {
        /// File.
        file: String,
        /// Line.
        line: u64,
        /// Column.
        column: &'static str,
        /// Field text.
        text: String,
    },
    /// A field is NaN or infinite.
    #[error("{file}:{line}: column `{column}`: value {value} is not finite")]
    NonFinite {
        /// File.
        file: String,
        /// Line.
        line: u64,
        /// Column.
        column: &'static str,
        /// Value.
        value: f64,
    },
    /// A field must be positive and is not.
    #[error("{file}:{line}: column `{column}`: value {value} must be positive")]
    NonPositive {
        /// File.
        file: String,
        /// Line.
        line: u64,
        /// Column.
        column: &'static str,
        /// Value.
        value: f64,
    },
    /// Altitudes not strictly increasing.
    #[error(
        "{file}:{line}: column `altitude_m`: {value} is not greater than the previous row's {previous}"
    )]
    NotIncreasing {
        /// File.
        file: String,
        /// Line.
        line: u64,
        /// This row's altitude.
        value: f64,
        /// The previous row's altitude.
        previous: f64,
    },
    /// Fewer than two data rows.
    #[error("{file}: needs at least 2 data rows, has {rows}")]
    TooFewRows {
        /// File.
        file: String,
        /// Rows found.
        rows: usize,
    },
}

/// Column names.
const COLUMNS: [&str; 5] = [
    "altitude_m",
    "temperature_K",
    "pressure_Pa",
    "density_kg_m3",
    "speed_of_sound_m_s",
];

/// A 1-D atmosphere table in altitude.
#[derive(Clone, Debug, PartialEq)]
pub struct TabulatedAtmosphere {
    source: String,
    altitude: Vec<f64>,
    temperature: Table1,
    ln_pressure: Table1,
    ln_density: Table1,
    speed_of_sound: Option<Table1>,
    policy: OutOfRange,
}

/// A linear 1-D table of `y` over the (already validated, strictly increasing) altitudes.
fn column_table(
    file: &str,
    name: &str,
    altitude: &[f64],
    y: Vec<f64>,
) -> Result<Table1, TableError> {
    Table1::new_1d(
        Some(name),
        Axis::named("altitude_m", altitude.to_vec(), Extrapolation::Clamp),
        y,
        Method::Linear,
    )
    .map_err(|e| TableError::Csv {
        file: file.to_string(),
        line: 0,
        message: e.to_string(),
    })
}

impl TabulatedAtmosphere {
    /// Loads a CSV file.
    ///
    /// # Errors
    /// [`TableError`] naming the file, line and column of the first problem.
    pub fn from_csv_path(path: impl AsRef<Path>, policy: OutOfRange) -> Result<Self, TableError> {
        let path = path.as_ref();
        let file = path.display().to_string();
        let reader = std::fs::File::open(path).map_err(|e| TableError::Io {
            file: file.clone(),
            message: e.to_string(),
        })?;
        Self::from_csv_reader(reader, &file, policy)
    }

    /// Loads CSV text from a reader; `source` names it in errors.
    ///
    /// # Errors
    /// [`TableError`] naming `source`, line and column of the first problem.
    pub fn from_csv_reader(
        reader: impl std::io::Read,
        source: &str,
        policy: OutOfRange,
    ) -> Result<Self, TableError> {
        let file = source.to_owned();
        let mut csv = csv::ReaderBuilder::new()
            .trim(csv::Trim::All)
            .comment(Some(b'#'))
            .from_reader(reader);
        let csv_error = |e: csv::Error| TableError::Csv {
            file: file.clone(),
            line: e.position().map_or(0, csv::Position::line),
            message: e.to_string(),
        };
        let header = csv.headers().map_err(csv_error)?.clone();
        let mut index: [Option<usize>; 5] = [None; 5];
        for (i, name) in header.iter().enumerate() {
            match COLUMNS.iter().position(|c| *c == name) {
                Some(k) if index[k].is_none() => index[k] = Some(i),
                _ => {
                    return Err(TableError::UnexpectedColumn {
                        file,
                        column: name.to_owned(),
                    });
                }
            }
        }
        let mut required = [0usize; 4];
        for k in 0..4 {
            required[k] = index[k].ok_or_else(|| TableError::MissingColumn {
                file: file.clone(),
                column: COLUMNS[k],
            })?;
        }
        let mut columns: [Vec<f64>; 5] = Default::default();
        let mut record = csv::StringRecord::new();
        let mut previous_altitude = f64::NEG_INFINITY;
        while csv.read_record(&mut record).map_err(csv_error)? {
            let line = record.position().map_or(0, csv::Position::line);
            for (k, column) in index.iter().enumerate() {
                let Some(i) = *column else { continue };
                let text = record.get(i).unwrap_or("");
                let name = COLUMNS[k];
                let value: f64 = text.parse().map_err(|_| TableError::NotANumber {
                    file: file.clone(),
                    line,
                    column: name,
                    text: text.to_owned(),
                })?;
                if !value.is_finite() {
                    return Err(TableError::NonFinite {
                        file,
                        line,
                        column: name,
                        value,
                    });
                }
                if k == 0 {
                    if value <= previous_altitude {
                        return Err(TableError::NotIncreasing {
                            file,
                            line,
                            value,
                            previous: previous_altitude,
                        });
                    }
                    previous_altitude = value;
                } else if value <= 0.0 {
                    return Err(TableError::NonPositive {
                        file,
                        line,
                        column: name,
                        value,
                    });
                }
                columns[k].push(value);
            }
        }
        let rows = columns[0].len();
        if rows < 2 {
            return Err(TableError::TooFewRows { file, rows });
        }
        let [altitude, temperature, pressure, density, speed] = columns;
        let speed_of_sound = match index[4] {
            Some(_) => Some(column_table(&file, "speed_of_sound_m_s", &altitude, speed)?),
            None => None,
        };
        Ok(Self {
            temperature: column_table(&file, "temperature_K", &altitude, temperature)?,
            ln_pressure: column_table(
                &file,
                "ln_pressure",
                &altitude,
                pressure.iter().map(|p| p.ln()).collect(),
            )?,
            ln_density: column_table(
                &file,
                "ln_density",
                &altitude,
                density.iter().map(|r| r.ln()).collect(),
            )?,
            speed_of_sound,
            source: file,
            altitude,
            policy,
        })
    }

    /// Where the table came from (path or the given source name).
    pub fn source(&self) -> &str {
        &self.source
    }

    /// Number of rows.
    pub fn len(&self) -> usize {
        self.altitude.len()
    }

    /// Always false for a loaded table (at least two rows).
    pub fn is_empty(&self) -> bool {
        self.altitude.is_empty()
    }
}

impl Atmosphere for TabulatedAtmosphere {
    fn eval<S: Scalar>(
        &self,
        input: &AtmosphereInput<S>,
    ) -> Result<AtmosphereState<S>, AtmosphereError> {
        let h = apply_range(
            self.name(),
            input.altitude,
            self.altitude_range(),
            self.policy,
        )?;
        let lookup = |tb: &Table1| {
            tb.eval1(h)
                .map_err(|e| AtmosphereError::Lookup(Box::new(e)))
        };
        let temperature = lookup(&self.temperature)?;
        let pressure = lookup(&self.ln_pressure)?.exp();
        let density = lookup(&self.ln_density)?.exp();
        let speed_of_sound = match &self.speed_of_sound {
            Some(a) => lookup(a)?,
            None => (pressure * GAMMA_AIR / density).sqrt(),
        };
        Ok(AtmosphereState {
            pressure,
            density,
            temperature,
            speed_of_sound,
            dynamic_viscosity: sutherland_viscosity(temperature),
            mean_molar_mass: density * temperature * R_STAR / pressure,
        })
    }

    fn name(&self) -> &'static str {
        "tabulated"
    }

    fn altitude_range(&self) -> (f64, f64) {
        let first = self.altitude.first().copied().unwrap_or(f64::NAN);
        let last = self.altitude.last().copied().unwrap_or(f64::NAN);
        (first, last)
    }

    fn policy(&self) -> OutOfRange {
        self.policy
    }
}
