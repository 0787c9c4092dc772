//! CSV results: `time` plus one column per recorded signal, named `component.variable`; the
//! header of units is kept in memory for the plots. Numbers as round-trippable decimals,
//! Booleans as 0/1, Strings as RFC 4180 text fields (quoted when they hold `,`, `"` or a line
//! break, quotes doubled).
//!
//! The rows go to a temporary file next to the results, renamed to the results' name once the
//! first row is on disk (so an older results file stays until the new run has rows); they are
//! flushed at least every [`FLUSH_INTERVAL`] so a crashing FMU costs at most the last rows, and
//! a received SIGINT/SIGTERM/SIGHUP stops the run before the next row (the file then ends with
//! complete rows).

use crate::master::{Buffers, Column, Observer};
use crate::value::ScalarType;
use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

/// Longest wall time rows stay in the write buffer.
pub const FLUSH_INTERVAL: Duration = Duration::from_millis(500);

/// The error `record` returns when a signal asked the run to stop.
pub const INTERRUPTED: &str = "interrupted";

/// Writes rows as they come and keeps the series that will be plotted.
pub struct ResultsWriter {
    writer: BufWriter<File>,
    /// The temporary file, until it is renamed to `path`.
    pending: Option<tempfile::TempPath>,
    path: PathBuf,
    last_flush: Instant,
    /// Rows written so far.
    pub rows: u64,
    columns: Vec<Column>,
    /// Indices into `columns` of the series to keep in memory.
    kept: Vec<usize>,
    pub times: Vec<f64>,
    /// One series per entry of `kept`.
    pub series: Vec<Vec<f64>>,
}

impl ResultsWriter {
    /// `kept`: column indices whose values are stored for plotting; `capacity`: expected rows.
    pub fn create(
        path: &Path,
        columns: Vec<Column>,
        kept: Vec<usize>,
        capacity: usize,
    ) -> Result<Self, String> {
        let dir = match path.parent() {
            Some(d) if !d.as_os_str().is_empty() => d,
            _ => Path::new("."),
        };
        let name = path
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_default();
        // 0666 less the umask, as File::create would give (tempfile's default is 0600).
        let temp = tempfile::Builder::new()
            .prefix(&format!(".{name}."))
            .suffix(".partial")
            .permissions(std::os::unix::fs::PermissionsExt::from_mode(0o666))
            .tempfile_in(dir)
            .map_err(|e| format!("cannot create a file in {}: {e}", dir.display()))?;
        let (file, pending) = temp.into_parts();
        let mut writer = BufWriter::with_capacity(1 << 16, file);
        let mut header = String::from("time");
        for c in &columns {
            header.push(',');
            header.push_str(&quote(&c.name));
        }
        writeln!(writer, "{header}").map_err(|e| e.to_string())?;
        let series = kept.iter().map(|_| Vec::with_capacity(capacity)).collect();
        Ok(Self {
            writer,
            pending: Some(pending),
            path: path.to_path_buf(),
            last_flush: Instant::now(),
            rows: 0,
            columns,
            kept,
            times: Vec::with_capacity(if capacity > 0 { capacity } else { 0 }),
            series,
        })
    }

    pub fn columns(&self) -> &[Column] {
        &self.columns
    }

    pub fn kept(&self) -> &[usize] {
        &self.kept
    }

    /// Writes the buffer out; the first time, the file takes its final name.
    fn flush_and_publish(&mut self) -> Result<(), String> {
        self.writer
            .flush()
            .map_err(|e| format!("cannot write {}: {e}", self.path.display()))?;
        self.last_flush = Instant::now();
        if let Some(pending) = self.pending.take() {
            pending.persist(&self.path).map_err(|e| {
                format!("cannot rename the results to {}: {e}", self.path.display())
            })?;
        }
        Ok(())
    }
}

fn quote(name: &str) -> String {
    let mut out = Vec::new();
    write_text(&mut out, name).expect("writing to memory");
    String::from_utf8(out).expect("UTF-8 in, UTF-8 out")
}

/// Writes a text field as RFC 4180 says: as it is, or, when it holds a comma, a double quote or
/// a line break, between double quotes with each double quote doubled. No allocation.
fn write_text(w: &mut impl Write, text: &str) -> std::io::Result<()> {
    if !text.contains([',', '"', '\n', '\r']) {
        return w.write_all(text.as_bytes());
    }
    w.write_all(b"\"")?;
    let mut pieces = text.split('"');
    if let Some(first) = pieces.next() {
        w.write_all(first.as_bytes())?;
    }
    for piece in pieces {
        w.write_all(b"\"\"")?;
        w.write_all(piece.as_bytes())?;
    }
    w.write_all(b"\"")
}

/// Writes a float round-trippably; scientific notation for very small or large magnitudes.
fn write_real(w: &mut impl Write, v: f64) -> std::io::Result<()> {
    let a = v.abs();
    if v == 0.0 || (1e-4..1e15).contains(&a) || !v.is_finite() {
        write!(w, "{v}")
    } else {
        write!(w, "{v:e}")
    }
}

fn value_of(c: &Column, b: &Buffers) -> f64 {
    match c.ty {
        ScalarType::Real => b.real_out[c.slot],
        ScalarType::Boolean => b.boolean_out[c.slot] as f64,
        ScalarType::String => f64::NAN, // not plotted
        _ => b.integer_out[c.slot] as f64,
    }
}

impl Observer for ResultsWriter {
    fn record(&mut self, time: f64, b: &Buffers) -> Result<(), String> {
        if crate::interrupt::received() != 0 {
            return Err(INTERRUPTED.into());
        }
        let w = &mut self.writer;
        let io = |e: std::io::Error| e.to_string();
        write_real(w, time).map_err(io)?;
        for c in &self.columns {
            match c.ty {
                ScalarType::Real => {
                    w.write_all(b",").map_err(io)?;
                    write_real(w, b.real_out[c.slot]).map_err(io)?;
                }
                ScalarType::Boolean => write!(w, ",{}", b.boolean_out[c.slot]).map_err(io)?,
                ScalarType::String => {
                    w.write_all(b",").map_err(io)?;
                    write_text(w, &b.string_out[c.slot]).map_err(io)?;
                }
                _ => write!(w, ",{}", b.integer_out[c.slot]).map_err(io)?,
            }
        }
        w.write_all(b"\n").map_err(io)?;
        self.rows += 1;
        if self.pending.is_some() || self.last_flush.elapsed() >= FLUSH_INTERVAL {
            self.flush_and_publish()?;
        }
        self.times.push(time);
        for (k, &ci) in self.kept.iter().enumerate() {
            self.series[k].push(value_of(&self.columns[ci], b));
        }
        Ok(())
    }

    fn finish(&mut self) -> Result<(), String> {
        self.flush_and_publish()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn field(text: &str) -> String {
        let mut out = Vec::new();
        write_text(&mut out, text).unwrap();
        String::from_utf8(out).unwrap()
    }

    #[test]
    fn text_fields_are_quoted_as_rfc_4180_says() {
        assert_eq!(field(""), "");
        assert_eq!(field("plain text"), "plain text");
        assert_eq!(field("a, b"), "\"a, b\"");
        assert_eq!(field("say \"hi\""), r#""say ""hi""""#);
        assert_eq!(field("two\nlines"), "\"two\nlines\"");
        assert_eq!(field("cr\r"), "\"cr\r\"");
        assert_eq!(quote("main.q[1]"), "main.q[1]");
    }
}
