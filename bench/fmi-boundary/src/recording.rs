//! Every recorded value of a run, kept bit for bit so two runs can be compared exactly.

use orchestrator::master::{Buffers, Observer};

/// Most values one run may keep (8 bytes each): 10^8 values are 800 MB, far above the dual
/// scan's ~10^6 (1443 rows of ~700 outputs).
pub const MAX_VALUES: usize = 100_000_000;

#[derive(Default)]
pub struct Recording {
    /// Per row: the time's bits, then every Real output's bits, every Integer and Boolean as
    /// i64 bits, and a hash of every String output.
    pub values: Vec<u64>,
    pub rows: usize,
    row_width: usize,
}

impl Recording {
    /// A recording sized for `rows` rows of `plan`'s outputs (values beyond [`MAX_VALUES`] refused).
    pub fn with_capacity(rows: usize, buffers: &Buffers) -> Result<Self, String> {
        let row_width = 1
            + buffers.real_out.len()
            + buffers.integer_out.len()
            + buffers.boolean_out.len()
            + buffers.string_out.len();
        let total = rows.saturating_mul(row_width);
        if total > MAX_VALUES {
            return Err(format!(
                "{rows} rows of {row_width} values: more than MAX_VALUES = {MAX_VALUES}"
            ));
        }
        Ok(Self {
            values: Vec::with_capacity(total),
            rows: 0,
            row_width,
        })
    }

    /// The first difference from `other`: (row, position in the row), or None when equal.
    pub fn first_difference(&self, other: &Recording) -> Option<(usize, usize)> {
        if self.values.len() != other.values.len() {
            let common = self.rows.min(other.rows);
            return Some((common, 0));
        }
        let k = self
            .values
            .iter()
            .zip(&other.values)
            .position(|(a, b)| a != b)?;
        Some((k / self.row_width.max(1), k % self.row_width.max(1)))
    }
}

/// FNV-1a of a String output, so a row keeps one number per String.
fn text_hash(text: &str) -> u64 {
    text.bytes().fold(0xcbf2_9ce4_8422_2325, |h, b| {
        (h ^ u64::from(b)).wrapping_mul(0x0100_0000_01b3)
    })
}

impl Observer for Recording {
    fn record(&mut self, time: f64, b: &Buffers) -> Result<(), String> {
        if self.values.len() + self.row_width > self.values.capacity() {
            return Err(format!(
                "more rows than the {} the recording was sized for",
                self.rows
            ));
        }
        self.values.push(time.to_bits());
        self.values.extend(b.real_out.iter().map(|x| x.to_bits()));
        self.values
            .extend(b.integer_out.iter().map(|&x| i64::from(x) as u64));
        self.values
            .extend(b.boolean_out.iter().map(|&x| i64::from(x) as u64));
        self.values
            .extend(b.string_out.iter().map(|s| text_hash(s)));
        self.rows += 1;
        Ok(())
    }

    fn finish(&mut self) -> Result<(), String> {
        Ok(())
    }
}
