//! CSV results: `time` plus one column per recorded signal, named `component.variable`; the
//! header of units is kept in memory for the plots. Numbers as round-trippable decimals,
//! Booleans as 0/1, Strings as RFC 4180 text fields (quoted when they hold `,`, `"` or a line
//! break, quotes doubled).
//!
//! The rows go to a temporary file next to the results, renamed to the results' name once the
//! first row is on disk (so an older results file stays until the new run has rows); they are
//! flushed at least every [`FLUSH_INTERVAL`] so a crashing FMU costs at most the last rows, and
//! a received SIGINT/SIGTERM/SIGHUP stops the run before the next row (the file then ends with
//! complete rows). The step loop only copies each row into a block; a thread formats the blocks
//! as text and writes them, so on two cores the text costs the loop almost nothing.

use crate::master::{Buffers, Column, Observer};
use crate::value::ScalarType;
use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};
use std::sync::mpsc::{Receiver, SyncSender, sync_channel};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

/// Longest wall time rows stay in the write buffer.
pub const FLUSH_INTERVAL: Duration = Duration::from_millis(500);

/// The error `record` returns when a signal asked the run to stop.
pub const INTERRUPTED: &str = "interrupted";

/// Rows copied into one block before it goes to the formatting thread: formatting every output
/// as text cost more than the simulation itself on the dual scan (~400 columns at 1 kHz), so it
/// runs beside the step loop, on the other core.
const ROWS_PER_BLOCK: usize = 32;

/// Blocks in rotation: one filling while the others are formatted or wait. The step loop waits
/// only when all are taken, so the rows in flight are bounded (the memory too).
const BLOCKS: usize = 4;

/// Wall time after which a partly filled block is handed over anyway, so the file is never more
/// than about [`FLUSH_INTERVAL`] behind the run.
const HAND_OVER_INTERVAL: Duration = Duration::from_millis(100);

/// Rows of values as the step loop recorded them (column order, split by type), for the
/// formatting thread. Allocated once; Strings keep their capacity from block to block.
struct RowBlock {
    times: Vec<f64>,
    reals: Vec<f64>,
    integers: Vec<i32>,
    strings: Vec<String>,
    rows: usize,
}

impl RowBlock {
    fn new(layout: &Layout) -> Self {
        Self {
            times: Vec::with_capacity(ROWS_PER_BLOCK),
            reals: Vec::with_capacity(ROWS_PER_BLOCK * layout.reals),
            integers: Vec::with_capacity(ROWS_PER_BLOCK * layout.integers),
            strings: vec![String::new(); ROWS_PER_BLOCK * layout.strings],
            rows: 0,
        }
    }

    fn clear(&mut self) {
        self.times.clear();
        self.reals.clear();
        self.integers.clear();
        self.rows = 0;
    }

    /// Appends one row: a gather per type over the slots the layout lists in column order
    /// (no per-column dispatch: this runs at every communication point).
    fn push_row(&mut self, time: f64, b: &Buffers, layout: &Layout) {
        self.times.push(time);
        self.reals
            .extend(layout.real_slots.iter().map(|&slot| b.real_out[slot]));
        self.integers
            .extend(layout.integer_slots.iter().map(|&(boolean, slot)| {
                if boolean {
                    b.boolean_out[slot]
                } else {
                    b.integer_out[slot]
                }
            }));
        let first = self.rows * layout.strings;
        for (k, &slot) in layout.string_slots.iter().enumerate() {
            let s = &mut self.strings[first + k];
            s.clear();
            s.push_str(&b.string_out[slot]);
        }
        self.rows += 1;
    }
}

/// How many columns of each kind a row has, their types in column order, and where the step
/// loop's buffers hold each kind's values (in column order).
#[derive(Clone)]
struct Layout {
    types: Vec<ScalarType>,
    reals: usize,
    integers: usize,
    strings: usize,
    real_slots: Vec<usize>,
    /// (Boolean, slot): Booleans and Integers share the block's integer rows.
    integer_slots: Vec<(bool, usize)>,
    string_slots: Vec<usize>,
}

impl Layout {
    fn of(columns: &[Column]) -> Self {
        let slots = |f: fn(&ScalarType) -> bool| -> Vec<usize> {
            columns
                .iter()
                .filter(|c| f(&c.ty))
                .map(|c| c.slot)
                .collect()
        };
        let real_slots = slots(|t| matches!(t, ScalarType::Real));
        let string_slots = slots(|t| matches!(t, ScalarType::String));
        let integer_slots: Vec<(bool, usize)> = columns
            .iter()
            .filter(|c| !matches!(c.ty, ScalarType::Real | ScalarType::String))
            .map(|c| (matches!(c.ty, ScalarType::Boolean), c.slot))
            .collect();
        Self {
            types: columns.iter().map(|c| c.ty).collect(),
            reals: real_slots.len(),
            integers: integer_slots.len(),
            strings: string_slots.len(),
            real_slots,
            integer_slots,
            string_slots,
        }
    }
}

/// The file side, owned by the formatting thread: the temporary file until its first rows are
/// on disk, then the results' name.
struct FileSink {
    writer: BufWriter<File>,
    pending: Option<tempfile::TempPath>,
    path: PathBuf,
    last_flush: Instant,
    /// Per Real column (time first): the last value written and its text. A third of the
    /// dual scan's values repeat from one row to the next (flags, padding joints, constant
    /// outputs): those are copied instead of formatted again.
    last_reals: Vec<RealText>,
}

/// A Real value (its bits) and the text written for it.
#[derive(Clone, Copy)]
struct RealText {
    bits: u64,
    len: u8,
    text: [u8; REAL_TEXT_CAPACITY],
}

/// Longest text [`write_real`] makes (a sign, 17 digits, "0." and 3 zeros, or an exponent;
/// "-inf"), with room to spare; a longer one is written without the cache.
const REAL_TEXT_CAPACITY: usize = 40;

impl RealText {
    /// Nothing written yet: no value has these bits and a zero length (NaN's bits could
    /// match a real NaN, so the empty length marks it).
    const EMPTY: RealText = RealText {
        bits: u64::MAX,
        len: 0,
        text: [0; REAL_TEXT_CAPACITY],
    };
}

/// Writes `v` as [`write_real`] does, from `cache` when it holds the same bits.
fn write_real_cached(w: &mut impl Write, v: f64, cache: &mut RealText) -> std::io::Result<()> {
    if cache.len > 0 && cache.bits == v.to_bits() {
        return w.write_all(&cache.text[..cache.len as usize]);
    }
    let mut text = [0u8; REAL_TEXT_CAPACITY];
    let mut cursor: &mut [u8] = &mut text;
    if write_real(&mut cursor, v).is_err() {
        *cache = RealText::EMPTY;
        return write_real(w, v);
    }
    let len = REAL_TEXT_CAPACITY - cursor.len();
    *cache = RealText {
        bits: v.to_bits(),
        len: len as u8,
        text,
    };
    w.write_all(&text[..len])
}

impl FileSink {
    fn write_block(&mut self, layout: &Layout, block: &RowBlock) -> Result<(), String> {
        let io = |e: std::io::Error| format!("cannot write {}: {e}", self.path.display());
        let w = &mut self.writer;
        if self.last_reals.len() != layout.reals + 1 {
            self.last_reals = vec![RealText::EMPTY; layout.reals + 1];
        }
        let (time_cache, real_caches) = self
            .last_reals
            .split_first_mut()
            .expect("a cache for the time column");
        let (mut r, mut i, mut s) = (0, 0, 0);
        let mut digits = decimal::itoa_buffer();
        for row in 0..block.rows {
            write_real_cached(w, block.times[row], time_cache).map_err(io)?;
            let mut column = 0;
            for ty in &layout.types {
                match ty {
                    ScalarType::Real => {
                        w.write_all(b",").map_err(io)?;
                        write_real_cached(w, block.reals[r], &mut real_caches[column])
                            .map_err(io)?;
                        r += 1;
                        column += 1;
                    }
                    ScalarType::String => {
                        w.write_all(b",").map_err(io)?;
                        write_text(w, &block.strings[s]).map_err(io)?;
                        s += 1;
                    }
                    _ => {
                        w.write_all(b",").map_err(io)?;
                        w.write_all(decimal::write_i32(block.integers[i], &mut digits))
                            .map_err(io)?;
                        i += 1;
                    }
                }
            }
            w.write_all(b"\n").map_err(io)?;
        }
        if self.pending.is_some() || self.last_flush.elapsed() >= FLUSH_INTERVAL {
            self.flush_and_publish()?;
        }
        Ok(())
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

    /// The formatting thread: blocks in, formatted, handed back; at the end (the step loop
    /// closed its side) the last flush. An error ends it at once, so the loop's next hand-over
    /// fails and the error is reported.
    fn serve(
        mut self,
        layout: Layout,
        blocks: Receiver<RowBlock>,
        free: SyncSender<RowBlock>,
        published: SyncSender<()>,
    ) -> Result<(), String> {
        for mut block in blocks {
            let first = self.pending.is_some();
            self.write_block(&layout, &block)?;
            if first {
                let _ = published.send(());
            }
            block.clear();
            // The loop may have finished and dropped its side: nothing waits for the block.
            let _ = free.send(block);
        }
        self.flush_and_publish()
    }
}

/// Writes rows as they come and keeps the series that will be plotted. The step loop copies
/// each row into a block; a thread formats the blocks and writes them (see [`ROWS_PER_BLOCK`]).
pub struct ResultsWriter {
    path: PathBuf,
    /// Rows recorded so far.
    pub rows: u64,
    columns: Vec<Column>,
    layout: Layout,
    /// Indices into `columns` of the series to keep in memory.
    kept: Vec<usize>,
    pub times: Vec<f64>,
    /// One series per entry of `kept`, complete after [`Observer::finish`].
    pub series: Vec<Vec<f64>>,
    /// The kept values as recorded, row by row (one contiguous append per row instead of one
    /// push per series); [`Observer::finish`] turns them into `series`.
    kept_rows: Vec<f64>,
    filling: Option<RowBlock>,
    to_sink: Option<SyncSender<RowBlock>>,
    free: Receiver<RowBlock>,
    sink: Option<JoinHandle<Result<(), String>>>,
    /// Until the first row is on disk under the results' name: the loop waits for it, so a
    /// run that dies right after (an FMU calling exit(), a crash) still leaves its first row.
    published: Option<Receiver<()>>,
    last_hand_over: Instant,
    /// The Real columns (slot in the output buffer, index into `columns`) and whether each has
    /// been reported not finite: a NaN or infinite output is warned about once per signal, with
    /// its time, so it never reaches the results unnoticed.
    real_columns: Vec<(usize, usize)>,
    warned_not_finite: Vec<bool>,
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
        let sink = FileSink {
            writer,
            pending: Some(pending),
            path: path.to_path_buf(),
            last_flush: Instant::now(),
            last_reals: Vec::new(),
        };
        let layout = Layout::of(&columns);
        let (to_sink, blocks) = sync_channel(BLOCKS);
        let (free_sender, free) = sync_channel(BLOCKS);
        for _ in 0..BLOCKS {
            free_sender
                .send(RowBlock::new(&layout))
                .expect("the channel holds every block");
        }
        let (published_sender, published) = sync_channel(1);
        let thread_layout = layout.clone();
        let sink = std::thread::Builder::new()
            .name("results-csv".into())
            .spawn(move || sink.serve(thread_layout, blocks, free_sender, published_sender))
            .map_err(|e| format!("cannot start the results writer: {e}"))?;
        let series = kept.iter().map(|_| Vec::new()).collect();
        let kept_rows = Vec::with_capacity(capacity.saturating_mul(kept.len()));
        let real_columns: Vec<(usize, usize)> = columns
            .iter()
            .enumerate()
            .filter(|(_, c)| c.ty == ScalarType::Real)
            .map(|(i, c)| (c.slot, i))
            .collect();
        let warned_not_finite = vec![false; real_columns.len()];
        Ok(Self {
            path: path.to_path_buf(),
            rows: 0,
            columns,
            layout,
            kept,
            times: Vec::with_capacity(capacity),
            series,
            kept_rows,
            filling: None,
            to_sink: Some(to_sink),
            free,
            sink: Some(sink),
            published: Some(published),
            last_hand_over: Instant::now(),
            real_columns,
            warned_not_finite,
        })
    }

    /// Warns once per signal about an output that is NaN or infinite at `time`.
    fn check_finite(&mut self, time: f64, b: &Buffers) {
        for (k, &(slot, ci)) in self.real_columns.iter().enumerate() {
            let v = b.real_out[slot];
            if !v.is_finite() && !self.warned_not_finite[k] {
                self.warned_not_finite[k] = true;
                crate::log::warn(&format!(
                    "{} is {v} at t = {time} s (recorded as it is; further non-finite values of this signal are not reported)",
                    self.columns[ci].name
                ));
            }
        }
    }

    pub fn columns(&self) -> &[Column] {
        &self.columns
    }

    pub fn kept(&self) -> &[usize] {
        &self.kept
    }

    /// The formatting thread's outcome once it has ended (its error, if any).
    fn join_sink(&mut self) -> Result<(), String> {
        self.to_sink = None;
        match self.sink.take() {
            Some(thread) => thread.join().unwrap_or_else(|_| {
                Err(format!(
                    "the results writer of {} failed",
                    self.path.display()
                ))
            }),
            None => Ok(()),
        }
    }

    fn hand_over(&mut self) -> Result<(), String> {
        let Some(block) = self.filling.take() else {
            return Ok(());
        };
        self.last_hand_over = Instant::now();
        let sent = self.to_sink.as_ref().map(|s| s.send(block));
        let published = match (&sent, self.published.take()) {
            (Some(Ok(())), Some(first)) => first.recv().is_ok(),
            _ => true,
        };
        match sent {
            Some(Ok(())) if published => Ok(()),
            // The thread ended early: it says why.
            _ => self.join_sink().and(Err(format!(
                "the results writer of {} stopped",
                self.path.display()
            ))),
        }
    }
}

impl Drop for ResultsWriter {
    fn drop(&mut self) {
        // Rows recorded are written even when the caller did not call finish (an error path).
        let _ = self.hand_over();
        let _ = self.join_sink();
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
/// The text is `{v}` (1e-4 ≤ |v| < 1e15) or `{v:e}` of std's formatting, made from Żmij's
/// shortest digits (the `zmij` crate, Schubfach-based; a third of Ryu's cost): formatting
/// floats was a fifth of the dual scan's loop with std's.
fn write_real(w: &mut impl Write, v: f64) -> std::io::Result<()> {
    let fixed = (1e-4..1e15).contains(&v.abs());
    if v == 0.0 || !v.is_finite() || decimal::may_tie(v) {
        return if fixed || v == 0.0 || !v.is_finite() {
            write!(w, "{v}")
        } else {
            write!(w, "{v:e}")
        };
    }
    let mut buffer = zmij::Buffer::new();
    let shortest = buffer.format_finite(v);
    // Where Żmij's layout already is std's, its text goes out as it is (most signals): fixed
    // notation in 1e-4..1e15 but for its ".0" after an integer; scientific below 1e-5 (its
    // negative exponents are std's; from 1e16 it writes "e+16" where std writes "e16", and it
    // switches notation at 1e-5 and 1e16, std at 1e-4 and 1e15: those are laid out anew).
    if fixed {
        let text = shortest.strip_suffix(".0").unwrap_or(shortest);
        return w.write_all(text.as_bytes());
    }
    if v.abs() < 1e-5 {
        return w.write_all(shortest.as_bytes());
    }
    let mut text = [0u8; decimal::MAX_LEN];
    let n = decimal::std_text(shortest, fixed, &mut text);
    w.write_all(&text[..n])
}

/// Std's text of a float from another shortest-digits formatter's (Żmij's): the same digits,
/// laid out as `Display` (`0.00012`, `1`, `123.5`) or `LowerExp` (`1.5e-7`, `1e20`) does.
mod decimal {
    /// Longest text: a sign, 17 significant digits, a point and up to 14 zeros before the
    /// digits (|v| ≥ 1e-4 in fixed notation, `0.0001…`) or a 4-character exponent.
    pub const MAX_LEN: usize = 40;

    /// Whether Żmij and std may choose different last digits for `v` (finite, nonzero): when
    /// `v` lies exactly halfway between two shortest candidates, Żmij rounds to even and std
    /// up. That needs an exact decimal expansion of at most 18 significant digits (one more
    /// than the longest shortest text): an integer-valued `v`, or m·2^-k (m odd) with
    /// m·5^k below 10^18. Such `v` are left to std; every other `v` has one shortest candidate.
    pub fn may_tie(v: f64) -> bool {
        let bits = v.to_bits();
        let biased_exponent = ((bits >> 52) & 0x7ff) as i32;
        let fraction = bits & ((1u64 << 52) - 1);
        let (mut m, mut e) = if biased_exponent == 0 {
            (fraction, -1074)
        } else {
            (fraction | (1u64 << 52), biased_exponent - 1075)
        };
        let zeros = m.trailing_zeros();
        m >>= zeros;
        e += zeros as i32;
        if e >= 0 {
            return true;
        }
        // The exact digits m·5^k, k = -e, in integers (no logarithm on this path): 5^28 alone
        // is above 10^19, and 10^19 keeps the margin of the old half-digit estimate.
        let k = e.unsigned_abs() as usize;
        k < POWERS_OF_5.len() && u128::from(m) * u128::from(POWERS_OF_5[k]) < 10u128.pow(19)
    }

    /// 5^k for k = 0..=27 (5^27 < 2^64), so the tie test multiplies once per value.
    const POWERS_OF_5: [u64; 28] = {
        let mut table = [1u64; 28];
        let mut k = 1;
        while k < table.len() {
            table[k] = table[k - 1] * 5;
            k += 1;
        }
        table
    };

    /// Writes into `out` the text of the nonzero finite number Żmij formatted as `shortest` (e.g.
    /// `-1.25e-7`, `0.001`, `123.0`, `1e+16`): fixed notation when `fixed`, else scientific.
    /// Returns the length written.
    pub fn std_text(shortest: &str, fixed: bool, out: &mut [u8; MAX_LEN]) -> usize {
        let (negative, rest) = match shortest.strip_prefix('-') {
            Some(r) => (true, r),
            None => (false, shortest),
        };
        let (mantissa, exponent) = match rest.split_once('e') {
            Some((m, e)) => (m, e.parse::<i32>().unwrap_or(0)),
            None => (rest, 0),
        };
        let (int_part, frac_part) = mantissa.split_once('.').unwrap_or((mantissa, ""));
        // All significant digits, without leading and trailing zeros; the value is
        // 0.DIGITS × 10^point.
        let mut digits = [0u8; 20];
        let mut count = 0;
        let mut point = int_part.len() as i32 + exponent;
        for &d in int_part.as_bytes().iter().chain(frac_part.as_bytes()) {
            if count == 0 && d == b'0' {
                point -= 1;
                continue;
            }
            if count < digits.len() {
                digits[count] = d;
                count += 1;
            }
        }
        while count > 1 && digits[count - 1] == b'0' {
            count -= 1;
        }
        let digits = &digits[..count];
        let mut n = 0;
        let mut put = |bytes: &[u8]| {
            out[n..n + bytes.len()].copy_from_slice(bytes);
            n += bytes.len();
        };
        if negative {
            put(b"-");
        }
        if fixed {
            if point <= 0 {
                put(b"0.");
                for _ in 0..-point {
                    put(b"0");
                }
                put(digits);
            } else if point as usize >= digits.len() {
                put(digits);
                for _ in 0..point as usize - digits.len() {
                    put(b"0");
                }
            } else {
                put(&digits[..point as usize]);
                put(b".");
                put(&digits[point as usize..]);
            }
        } else {
            put(&digits[..1]);
            if digits.len() > 1 {
                put(b".");
                put(&digits[1..]);
            }
            put(b"e");
            let mut exp = itoa_buffer();
            let e = write_i32(point - 1, &mut exp);
            put(e);
        }
        n
    }

    pub(super) fn itoa_buffer() -> [u8; 12] {
        [0; 12]
    }

    /// Decimal text of `x` in `buf`.
    pub(super) fn write_i32(x: i32, buf: &mut [u8; 12]) -> &[u8] {
        let mut k = buf.len();
        let mut m = x.unsigned_abs();
        loop {
            k -= 1;
            buf[k] = b'0' + (m % 10) as u8;
            m /= 10;
            if m == 0 {
                break;
            }
        }
        if x < 0 {
            k -= 1;
            buf[k] = b'-';
        }
        &buf[k..]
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
        if self.filling.is_none() {
            match self.free.recv() {
                Ok(block) => self.filling = Some(block),
                // Every block is gone only when the thread ended early: it says why.
                Err(_) => {
                    return self.join_sink().and(Err(format!(
                        "the results writer of {} stopped",
                        self.path.display()
                    )));
                }
            }
        }
        self.check_finite(time, b);
        let block = self.filling.as_mut().expect("a block to fill");
        block.push_row(time, b, &self.layout);
        let full = block.rows == ROWS_PER_BLOCK;
        self.rows += 1;
        self.times.push(time);
        let columns = &self.columns;
        self.kept_rows
            .extend(self.kept.iter().map(|&ci| value_of(&columns[ci], b)));
        // The first row at once, so the file takes its name as soon as the run has a row.
        if full || self.rows == 1 || self.last_hand_over.elapsed() >= HAND_OVER_INTERVAL {
            self.hand_over()?;
        }
        Ok(())
    }

    fn finish(&mut self) -> Result<(), String> {
        let width = self.kept.len();
        if width > 0 {
            for (k, series) in self.series.iter_mut().enumerate() {
                series.extend(self.kept_rows.iter().skip(k).step_by(width));
            }
        }
        self.kept_rows = Vec::new();
        self.hand_over()?;
        self.join_sink()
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

    fn real(v: f64) -> String {
        let mut out = Vec::new();
        write_real(&mut out, v).unwrap();
        String::from_utf8(out).unwrap()
    }

    /// What the results held before the fast formatter: std's text.
    fn std_real(v: f64) -> String {
        if v == 0.0 || (1e-4..1e15).contains(&v.abs()) || !v.is_finite() {
            format!("{v}")
        } else {
            format!("{v:e}")
        }
    }

    #[test]
    fn reals_are_written_as_std_formats_them() {
        for v in [
            1.0,
            -1.0,
            0.1,
            1e-4,
            9.999e-5,
            1e15,
            999999999999999.9,
            1.5e-7,
            123.456,
            1e300,
            f64::MIN_POSITIVE,
            5e-324,
            f64::MAX,
            0.30000000000000004,
            -0.0,
            0.0,
            1e-5,
            f64::NAN,
            f64::INFINITY,
            f64::NEG_INFINITY,
            1442.0,
            0.001,
            2.5e16,
            // exactly halfway between two shortest candidates (Ryu: to even, std: up)
            f64::from_bits(0x4317_9085_685d_83c9),
            f64::from_bits(0x4306_6d13_de51_1b02),
        ] {
            assert_eq!(real(v), std_real(v), "{v:?}");
        }
        // Random bit patterns (every exponent) and random values at the signals' scales: a
        // fixed-seed xorshift, so a failure reproduces.
        const TRIALS: usize = 300_000;
        let mut state: u64 = 0x9e37_79b9_7f4a_7c15;
        let mut next = || {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            state
        };
        for _ in 0..TRIALS {
            let bits = f64::from_bits(next());
            let scaled =
                (next() as f64 / u64::MAX as f64 - 0.5) * 10f64.powi((next() % 24) as i32 - 12);
            for v in [bits, scaled] {
                assert_eq!(real(v), std_real(v), "{v:?} (bits {:#x})", v.to_bits());
            }
        }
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

    fn column(name: &str, ty: ScalarType, slot: usize) -> Column {
        Column {
            name: name.into(),
            unit: None,
            ty,
            slot,
        }
    }

    #[test]
    fn a_non_finite_output_is_reported_once_per_signal() {
        let dir = tempfile::tempdir().unwrap();
        let columns = vec![
            column("a.x", ScalarType::Real, 0),
            column("a.y", ScalarType::Real, 1),
        ];
        let mut w =
            ResultsWriter::create(&dir.path().join("results.csv"), columns, vec![], 0).unwrap();
        let mut b = Buffers {
            real_out: vec![0.0; 2],
            integer_out: vec![],
            boolean_out: vec![],
            string_out: vec![],
            real_in: Vec::new(),
            integer_in: Vec::new(),
            boolean_in: Vec::new(),
        };
        w.record(0.0, &b).unwrap();
        assert_eq!(w.warned_not_finite, vec![false, false]);
        b.real_out[1] = f64::INFINITY;
        w.record(0.001, &b).unwrap();
        b.real_out[1] = f64::NAN;
        w.record(0.002, &b).unwrap();
        assert_eq!(
            w.warned_not_finite,
            vec![false, true],
            "a.y once, a.x never"
        );
        w.finish().unwrap();
        let text = std::fs::read_to_string(dir.path().join("results.csv")).unwrap();
        assert!(
            text.contains("inf") && text.contains("NaN"),
            "recorded as it is: {text}"
        );
    }

    #[test]
    fn rows_through_the_formatting_thread_are_written_in_order_and_whole() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("results.csv");
        let columns = vec![
            column("a.x", ScalarType::Real, 0),
            column("a.on", ScalarType::Boolean, 0),
            column("a.n", ScalarType::Integer, 0),
            column("a.why", ScalarType::String, 0),
            column("a.y", ScalarType::Real, 1),
        ];
        let mut w = ResultsWriter::create(&path, columns, vec![4], 0).unwrap();
        let mut b = Buffers {
            real_out: vec![0.0; 2],
            integer_out: vec![0],
            boolean_out: vec![0],
            string_out: vec![String::new()],
            real_in: Vec::new(),
            integer_in: Vec::new(),
            boolean_in: Vec::new(),
        };
        // More rows than the blocks in rotation hold, so blocks are reused.
        let rows = 5 * BLOCKS * ROWS_PER_BLOCK + 7;
        let mut expected = String::from("time,a.x,a.on,a.n,a.why,a.y\n");
        for k in 0..rows {
            let t = k as f64 * 1e-3;
            b.real_out[0] = 0.1 * k as f64;
            b.real_out[1] = -1.5e-7 * k as f64;
            b.boolean_out[0] = (k % 2) as i32;
            b.integer_out[0] = k as i32 - 3;
            b.string_out[0] = if k % 3 == 0 {
                format!("row {k}, quoted")
            } else {
                String::new()
            };
            w.record(t, &b).unwrap();
            if k == 0 {
                // The first row is on disk under the results' name before the run goes on.
                let text = std::fs::read_to_string(&path).unwrap();
                assert_eq!(text.lines().count(), 2, "{text}");
            }
            expected += &format!(
                "{},{},{},{},{},{}\n",
                real(t),
                real(b.real_out[0]),
                b.boolean_out[0],
                b.integer_out[0],
                field(&b.string_out[0]),
                real(b.real_out[1])
            );
        }
        w.finish().unwrap();
        assert_eq!(std::fs::read_to_string(&path).unwrap(), expected);
        assert_eq!(w.rows as usize, rows);
        assert_eq!(w.series[0].len(), rows);
    }
}
