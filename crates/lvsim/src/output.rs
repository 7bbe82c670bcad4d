//! *userOutput*: the signal catalogue.
//!
//! Every component publishes named signals, each name carrying its unit suffix
//! (`thrust_N`, `mach`, `CL`, `delta_elevon_left_deg`, `altitude_m`). Names are registered
//! once, when a run is set up, and get a [`SignalId`]; during the run components write values
//! into a preallocated [`Record`] by id (no allocation, no string lookups in the hot path).
//! Outputs, events and later tools select signals by name through the [`Catalogue`].
//! A time history is a [`Rows`] table: every row's values in one flat buffer (row-major), so
//! that recording a row appends to it instead of allocating (and later freeing) a vector
//! per row.

/// Index of a signal in a [`Catalogue`] and its [`Record`]s.
#[derive(Copy, Clone, Debug, PartialEq, Eq, Hash)]
pub struct SignalId(pub usize);

/// Problems with signal names.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum SignalError {
    /// Two components registered the same name.
    #[error("signal {0:?} registered twice")]
    Duplicate(String),
    /// A name does not follow the convention (non-empty, `[A-Za-z0-9_.]`).
    #[error("signal name {0:?} is not of the form [A-Za-z0-9_.]+")]
    BadName(String),
    /// A requested signal does not exist.
    #[error("unknown signal {name:?}; known signals include: {known}")]
    Unknown {
        /// The name asked for.
        name: String,
        /// Some known names.
        known: String,
    },
}

/// The names of all signals of a run.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Catalogue {
    names: Vec<String>,
}

impl Catalogue {
    /// An empty catalogue.
    pub fn new() -> Self {
        Self::default()
    }

    /// Registers `name`; names must be unique and of the form `[A-Za-z0-9_.]+`, with the unit
    /// as the last `_` part where the quantity has one (`thrust_N`, `altitude_m`).
    pub fn register(&mut self, name: &str) -> Result<SignalId, SignalError> {
        if name.is_empty()
            || !name
                .chars()
                .all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '.')
        {
            return Err(SignalError::BadName(name.to_string()));
        }
        if self.names.iter().any(|n| n == name) {
            return Err(SignalError::Duplicate(name.to_string()));
        }
        self.names.push(name.to_string());
        Ok(SignalId(self.names.len() - 1))
    }

    /// The id of `name`.
    pub fn id(&self, name: &str) -> Result<SignalId, SignalError> {
        self.names
            .iter()
            .position(|n| n == name)
            .map(SignalId)
            .ok_or_else(|| SignalError::Unknown {
                name: name.to_string(),
                known: self
                    .names
                    .iter()
                    .take(12)
                    .cloned()
                    .collect::<Vec<_>>()
                    .join(", "),
            })
    }

    /// All names, in id order.
    pub fn names(&self) -> &[String] {
        &self.names
    }

    /// Number of signals.
    pub fn len(&self) -> usize {
        self.names.len()
    }

    /// Whether there are none.
    pub fn is_empty(&self) -> bool {
        self.names.is_empty()
    }

    /// A record with one NaN slot per signal (NaN: not written this step).
    pub fn record(&self) -> Record {
        Record {
            values: vec![f64::NAN; self.names.len()],
        }
    }
}

/// Values of all signals at one instant.
#[derive(Clone, Debug, PartialEq)]
pub struct Record {
    values: Vec<f64>,
}

impl Record {
    /// Writes a value.
    #[inline]
    pub fn set(&mut self, id: SignalId, value: f64) {
        if let Some(v) = self.values.get_mut(id.0) {
            *v = value;
        }
    }

    /// Reads a value.
    #[inline]
    pub fn get(&self, id: SignalId) -> f64 {
        self.values.get(id.0).copied().unwrap_or(f64::NAN)
    }

    /// All values in id order.
    pub fn values(&self) -> &[f64] {
        &self.values
    }
}

/// A time history: rows of the values of all signals of a [`Catalogue`], in id order, stored
/// flat (row-major, one allocation for the whole history).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Rows {
    width: usize,
    values: Vec<f64>,
}

impl Rows {
    /// An empty history of rows of `width` signals (the catalogue's length).
    pub fn new(width: usize) -> Self {
        Self {
            width,
            values: Vec::new(),
        }
    }

    /// An empty history for the signals of `catalogue`.
    pub fn for_catalogue(catalogue: &Catalogue) -> Self {
        Self::new(catalogue.len())
    }

    /// An empty history of rows of `width` signals with room for `rows` rows (one allocation
    /// when the number of rows is known beforehand; more rows still fit, by growth).
    pub fn with_capacity(width: usize, rows: usize) -> Self {
        Self {
            width,
            values: Vec::with_capacity(width.saturating_mul(rows)),
        }
    }

    /// Signals per row.
    pub fn width(&self) -> usize {
        self.width
    }

    /// Number of rows.
    pub fn len(&self) -> usize {
        self.values.len().checked_div(self.width).unwrap_or(0)
    }

    /// Whether there are none.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Row `k` (values in id order).
    pub fn row(&self, k: usize) -> Option<&[f64]> {
        let w = self.width;
        self.values.get(k * w..(k + 1) * w)
    }

    /// The last row.
    pub fn last(&self) -> Option<&[f64]> {
        self.len().checked_sub(1).and_then(|k| self.row(k))
    }

    /// The rows in order.
    pub fn iter(&self) -> impl ExactSizeIterator<Item = &[f64]> + '_ {
        // `max(1)`: `chunks_exact` needs a non-zero size; a zero width has no values.
        self.values.chunks_exact(self.width.max(1))
    }

    /// Signal `id` of row `k` (NaN for a row or id out of range).
    pub fn get(&self, k: usize, id: SignalId) -> f64 {
        self.row(k)
            .and_then(|r| r.get(id.0))
            .copied()
            .unwrap_or(f64::NAN)
    }

    /// Signal `id` over all rows (NaN for an id out of range).
    pub fn column(&self, id: SignalId) -> Vec<f64> {
        self.iter()
            .map(|r| r.get(id.0).copied().unwrap_or(f64::NAN))
            .collect()
    }

    /// Appends a row with one NaN slot per signal (NaN: not written) and returns it for
    /// writing.
    pub fn push(&mut self) -> RowMut<'_> {
        let start = self.values.len();
        self.values.resize(start + self.width, f64::NAN);
        RowMut(&mut self.values[start..])
    }

    /// Appends a row whose first signals (ids `0 .. leading.len()`) are `leading` and the
    /// rest NaN, and returns it for writing the rest (values beyond the width are dropped).
    pub fn push_leading(&mut self, leading: &[f64]) -> RowMut<'_> {
        let start = self.values.len();
        let n = leading.len().min(self.width);
        self.values.extend_from_slice(&leading[..n]);
        self.values.resize(start + self.width, f64::NAN);
        RowMut(&mut self.values[start..])
    }

    /// Removes the last row (e.g. one whose writing failed).
    pub fn pop(&mut self) {
        let n = self.values.len().saturating_sub(self.width);
        self.values.truncate(n);
    }

    /// Appends `record` as a row (its values beyond the width are dropped, missing ones NaN).
    pub fn push_record(&mut self, record: &Record) {
        let mut row = self.push();
        for (k, v) in record.values().iter().enumerate() {
            row.set(SignalId(k), *v);
        }
    }
}

/// A row of [`Rows`] being written, by signal id (as [`Record::set`]).
#[derive(Debug)]
pub struct RowMut<'a>(&'a mut [f64]);

impl RowMut<'_> {
    /// Writes a value (ignored for an id out of range).
    #[inline]
    pub fn set(&mut self, id: SignalId, value: f64) {
        if let Some(v) = self.0.get_mut(id.0) {
            *v = value;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn register_lookup_and_errors() {
        let mut c = Catalogue::new();
        let t = c.register("thrust_N").unwrap();
        let m = c.register("mach").unwrap();
        assert_eq!(c.id("mach").unwrap(), m);
        assert!(matches!(c.register("mach"), Err(SignalError::Duplicate(_))));
        assert!(matches!(
            c.register("alpha deg"),
            Err(SignalError::BadName(_))
        ));
        let e = c.id("CL").unwrap_err().to_string();
        assert!(e.contains("thrust_N"), "{e}");
        let mut r = c.record();
        assert!(r.get(t).is_nan());
        r.set(t, 1.5e6);
        assert_eq!(r.get(t), 1.5e6);
    }

    #[test]
    fn rows_store_each_row_in_id_order() {
        let mut c = Catalogue::new();
        let a = c.register("a").unwrap();
        let b = c.register("b_m").unwrap();
        let mut rows = Rows::for_catalogue(&c);
        assert!(rows.is_empty() && rows.last().is_none());
        rows.push().set(b, 2.0);
        let mut r = rows.push();
        r.set(a, 3.0);
        r.set(b, 4.0);
        r.set(SignalId(7), 9.0); // out of range: ignored
        assert_eq!(rows.len(), 2);
        assert!(rows.get(0, a).is_nan());
        assert_eq!(rows.get(0, b), 2.0);
        assert_eq!(rows.last(), Some(&[3.0, 4.0][..]));
        assert_eq!(rows.column(b), vec![2.0, 4.0]);
        assert!(rows.get(2, a).is_nan() && rows.get(0, SignalId(2)).is_nan());
        assert_eq!(rows.iter().count(), 2);
        rows.pop();
        assert_eq!(rows.len(), 1);
        rows.push_leading(&[6.0]).set(b, 7.0);
        assert_eq!(rows.last(), Some(&[6.0, 7.0][..]));
        rows.push_leading(&[1.0, 2.0, 3.0]);
        assert_eq!(rows.last(), Some(&[1.0, 2.0][..]));
        rows.pop();
        rows.pop();
        let mut rec = c.record();
        rec.set(a, 5.0);
        rows.push_record(&rec);
        assert_eq!(rows.row(1).unwrap()[0], 5.0);
        assert!(rows.row(1).unwrap()[1].is_nan());
    }
}
