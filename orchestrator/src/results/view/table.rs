//! The recorded signals the view reads, from `results.csv`: the time column and the columns a
//! caller names, as numbers (text cells, such as `main.stop_reason`, are never requested).

use std::collections::HashMap;
use std::path::Path;

/// Most rows of `results.csv` the view reads (all kept in memory, 8 bytes per row and used
/// column); a longer run is refused with a hint to record fewer rows.
pub const MAX_VIEW_ROWS: usize = 2_000_000;
/// Largest results.csv read (bytes), by the view and by a sweep's metrics: the dual scan
/// writes about 10 MB per simulated 1.4 s of every output at every step.
pub const MAX_RESULTS_BYTES: u64 = 4 << 30;

/// Columns of `results.csv` by name, each as many values as `times_s`.
pub struct Table {
    /// The `time` column, s.
    pub times_s: Vec<f64>,
    columns: HashMap<String, Vec<f64>>,
}

impl Table {
    /// Reads `path`, keeping the columns for which `wanted(name)` holds.
    pub fn read(path: &Path, wanted: impl Fn(&str) -> bool) -> Result<Self, String> {
        let at = |e: &dyn std::fmt::Display| format!("{}: {e}", path.display());
        let file = crate::files::open_bounded(path, MAX_RESULTS_BYTES, "MAX_RESULTS_BYTES")
            .map_err(|e| at(&e))?;
        let mut reader = ::csv::ReaderBuilder::new()
            .has_headers(true)
            .from_reader(file);
        let header = reader.headers().map_err(|e| at(&e))?.clone();
        if header.get(0) != Some("time") {
            return Err(at(&"the first column is not 'time'"));
        }
        let kept: Vec<(usize, String)> = header
            .iter()
            .enumerate()
            .skip(1)
            .filter(|(_, name)| wanted(name))
            .map(|(i, name)| (i, name.to_string()))
            .collect();
        let mut times_s = Vec::new();
        let mut values: Vec<Vec<f64>> = vec![Vec::new(); kept.len()];
        let mut record = ::csv::StringRecord::new();
        while reader.read_record(&mut record).map_err(|e| at(&e))? {
            if times_s.len() == MAX_VIEW_ROWS {
                return Err(at(&format!(
                    "more than MAX_VIEW_ROWS = {MAX_VIEW_ROWS} rows: record fewer \
                     (--output-interval) or skip the view (--no-view)"
                )));
            }
            let number = |i: usize| {
                record
                    .get(i)
                    .and_then(|s| s.trim().parse::<f64>().ok())
                    .unwrap_or(f64::NAN)
            };
            times_s.push(number(0));
            for ((i, _), column) in kept.iter().zip(values.iter_mut()) {
                column.push(number(*i));
            }
        }
        let columns = kept.into_iter().map(|(_, n)| n).zip(values).collect();
        Ok(Self { times_s, columns })
    }

    /// The column `name`, if recorded.
    pub fn column(&self, name: &str) -> Option<&[f64]> {
        self.columns.get(name).map(Vec::as_slice)
    }

    /// The columns `<prefix>[1]`..`<prefix>[n]`, if all are recorded.
    pub fn vector(&self, prefix: &str, n: usize) -> Option<Vec<&[f64]>> {
        (1..=n)
            .map(|i| self.column(&format!("{prefix}[{i}]")))
            .collect()
    }
}
