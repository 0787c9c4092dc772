//! The trait a block implements: the only code a block author writes besides its logic.

use std::fmt;
use std::path::Path;

use crate::logger::Logger;
use crate::variables::Variables;

/// What the layer passes to every block call.
pub struct Context<'a> {
    /// The importer's instance name (for messages).
    pub instance_name: &'a str,
    /// The FMU's `resources/` directory, decoded from fmuResourceLocation (None if the
    /// importer gave no location).
    pub resources_dir: Option<&'a Path>,
    /// Logger: `ctx.log.warning(format_args!(..))`; sends only what the importer wants.
    pub log: &'a Logger,
    /// Start time from fmi2SetupExperiment (s).
    pub start_time_s: f64,
    /// Stop time from fmi2SetupExperiment (s), if defined.
    pub stop_time_s: Option<f64>,
}

/// A block failure: the message is logged (status Error) and the call returns fmi2Error.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct BlockError(pub String);

impl BlockError {
    pub fn new(message: impl Into<String>) -> Self {
        BlockError(message.into())
    }
}

impl fmt::Display for BlockError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for BlockError {}

impl From<String> for BlockError {
    fn from(message: String) -> Self {
        BlockError(message)
    }
}

impl From<&str> for BlockError {
    fn from(message: &str) -> Self {
        BlockError(message.to_owned())
    }
}

pub type BlockResult<T> = Result<T, BlockError>;

/// Result of one successful `do_step`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum StepOutcome {
    /// The step reached t + h; continue.
    Continue,
    /// The step reached t + h and the block asks the importer to stop the simulation
    /// (fmi2DoStep returns fmi2Discard, fmi2GetBooleanStatus(fmi2Terminated) is true).
    Terminate,
}

/// A block of the control architecture, exported as one FMI 2.0 CS FMU by
/// [`export_fmi2!`](crate::export_fmi2).
///
/// Call order per instance: `instantiate` (fmi2Instantiate and fmi2Reset) → `initialize`
/// (at fmi2ExitInitializationMode, and earlier if outputs are read in initialization mode
/// after parameters changed: it must rebuild everything from the parameters, so calling it
/// again is harmless) → `calculate_outputs` / `do_step` alternately. `Clone` is the FMU
/// state copy (fmi2GetFMUstate): keep constant, heavy data (robot models) behind an `Arc`.
pub trait Block: Clone + Send + Sized + 'static {
    /// Creates the block's state from nothing but the context (no parameters yet).
    fn instantiate(ctx: &Context<'_>) -> BlockResult<Self>;

    /// Parameters are final: build models from them, set initial internal state, and
    /// write outputs that are known at initialisation if any.
    fn initialize(&mut self, vars: &mut Variables, ctx: &Context<'_>) -> BlockResult<()>;

    /// Writes the outputs at time `time_s` from the inputs and the internal state. Called
    /// by the layer on fmi2Get* whenever an input or parameter changed or a step was made
    /// since the last call, so a master can set an input and read the output of a direct
    /// feedthrough block at the same communication point.
    fn calculate_outputs(
        &mut self,
        vars: &mut Variables,
        time_s: f64,
        ctx: &Context<'_>,
    ) -> BlockResult<()>;

    /// Advances the internal state from `time_s` to `time_s + step_s` with the inputs held.
    /// Outputs are recalculated afterwards by `calculate_outputs(time_s + step_s)`.
    fn do_step(
        &mut self,
        vars: &mut Variables,
        time_s: f64,
        step_s: f64,
        ctx: &Context<'_>,
    ) -> BlockResult<StepOutcome>;

    /// Writes the internal state that is not in `Variables` (e.g. integrator state, warm
    /// start) for fmi2SerializeFMUstate. Models rebuilt by `initialize` need not be saved.
    fn save_state(&self, _out: &mut StateWriter<'_>) {}

    /// Reads what `save_state` wrote, into a block freshly instantiated and initialised
    /// from the saved parameters.
    fn load_state(&mut self, _input: &mut StateReader<'_>) -> BlockResult<()> {
        Ok(())
    }
}

/// Little-endian writer for a block's serialised internal state.
pub struct StateWriter<'a> {
    bytes: &'a mut Vec<u8>,
}

impl<'a> StateWriter<'a> {
    pub(crate) fn new(bytes: &'a mut Vec<u8>) -> Self {
        StateWriter { bytes }
    }
    pub fn f64(&mut self, x: f64) {
        self.bytes.extend_from_slice(&x.to_le_bytes());
    }
    pub fn f64s(&mut self, xs: &[f64]) {
        self.u32(xs.len() as u32);
        for &x in xs {
            self.f64(x);
        }
    }
    pub fn u32(&mut self, x: u32) {
        self.bytes.extend_from_slice(&x.to_le_bytes());
    }
    pub fn i32(&mut self, x: i32) {
        self.bytes.extend_from_slice(&x.to_le_bytes());
    }
    pub fn bool(&mut self, x: bool) {
        self.bytes.push(u8::from(x));
    }
    pub fn bytes(&mut self, xs: &[u8]) {
        self.u32(xs.len() as u32);
        self.bytes.extend_from_slice(xs);
    }
}

/// Most values (f64, i32, bool or bytes) one length prefix of a serialised FMU state may
/// announce. A length is also checked against the bytes left before anything is allocated,
/// so a corrupted length is refused instead of sizing an allocation; 2^24 is far above any
/// block's state (the largest, InverseKinematics, holds a few hundred numbers).
pub const MAX_STATE_ITEMS: usize = 1 << 24;

/// Reader matching [`StateWriter`]; every read checks the remaining length.
pub struct StateReader<'a> {
    bytes: &'a [u8],
}

impl<'a> StateReader<'a> {
    pub(crate) fn new(bytes: &'a [u8]) -> Self {
        StateReader { bytes }
    }
    fn take(&mut self, n: usize) -> BlockResult<&'a [u8]> {
        if self.bytes.len() < n {
            return Err(BlockError::new(format!(
                "serialized FMU state truncated: wanted {n} more bytes, {} left",
                self.bytes.len()
            )));
        }
        let (head, tail) = self.bytes.split_at(n);
        self.bytes = tail;
        Ok(head)
    }
    fn array<const N: usize>(&mut self) -> BlockResult<[u8; N]> {
        let mut out = [0; N];
        out.copy_from_slice(self.take(N)?);
        Ok(out)
    }
    pub fn f64(&mut self) -> BlockResult<f64> {
        Ok(f64::from_le_bytes(self.array()?))
    }
    /// Reads a slice written by [`StateWriter::f64s`] into `out`, which must have its length.
    pub fn f64s_into(&mut self, out: &mut [f64]) -> BlockResult<()> {
        let n = self.length(8, "f64 values")?;
        if n != out.len() {
            return Err(BlockError::new(format!(
                "serialized FMU state holds {n} values where {} are expected",
                out.len()
            )));
        }
        for x in out {
            *x = self.f64()?;
        }
        Ok(())
    }
    pub fn u32(&mut self) -> BlockResult<u32> {
        Ok(u32::from_le_bytes(self.array()?))
    }
    /// Reads a length prefix of items of `item_bytes` bytes each and checks it against
    /// [`MAX_STATE_ITEMS`] and the bytes left, before the caller allocates or loops on it.
    /// `what` names the items in the error.
    pub fn length(&mut self, item_bytes: usize, what: &str) -> BlockResult<usize> {
        let n = self.u32()? as usize;
        if n > MAX_STATE_ITEMS {
            return Err(BlockError::new(format!(
                "serialized FMU state announces {n} {what}, more than MAX_STATE_ITEMS = {MAX_STATE_ITEMS}"
            )));
        }
        let needed = n.saturating_mul(item_bytes.max(1));
        if needed > self.bytes.len() {
            return Err(BlockError::new(format!(
                "serialized FMU state announces {n} {what} ({needed} bytes), only {} bytes left",
                self.bytes.len()
            )));
        }
        Ok(n)
    }
    /// Reads a slice written by [`StateWriter::f64s`] of any length (bounded by
    /// [`Self::length`]).
    pub fn f64s_vec(&mut self, what: &str) -> BlockResult<Vec<f64>> {
        let n = self.length(8, what)?;
        let mut out = Vec::with_capacity(n);
        for _ in 0..n {
            out.push(self.f64()?);
        }
        Ok(out)
    }
    pub fn i32(&mut self) -> BlockResult<i32> {
        Ok(i32::from_le_bytes(self.array()?))
    }
    pub fn bool(&mut self) -> BlockResult<bool> {
        match self.array::<1>()?[0] {
            0 => Ok(false),
            1 => Ok(true),
            b => Err(BlockError::new(format!(
                "serialized FMU state has {b} where a boolean is expected"
            ))),
        }
    }
    pub fn bytes(&mut self) -> BlockResult<&'a [u8]> {
        let n = self.length(1, "bytes")?;
        self.take(n)
    }
    /// Bytes not yet read (0 at the end of a well-formed state).
    pub fn remaining(&self) -> usize {
        self.bytes.len()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_corrupted_length_is_refused_before_anything_is_allocated() {
        // u32::MAX - 1 f64 values announced, 8 bytes present: would be a 34 GB allocation.
        let mut bytes = Vec::new();
        let mut w = StateWriter::new(&mut bytes);
        w.u32(u32::MAX - 1);
        w.f64(1.0);
        let e = StateReader::new(&bytes).f64s_vec("numbers").unwrap_err();
        assert!(e.0.contains("MAX_STATE_ITEMS"), "{e}");
        // Below the limit but beyond the bytes left.
        let mut bytes = Vec::new();
        let mut w = StateWriter::new(&mut bytes);
        w.u32(1000);
        w.f64(1.0);
        let e = StateReader::new(&bytes).f64s_vec("numbers").unwrap_err();
        assert!(
            e.0.contains("1000 numbers") && e.0.contains("8 bytes left"),
            "{e}"
        );
        let e = StateReader::new(&bytes).bytes().unwrap_err();
        assert!(e.0.contains("only 8 bytes left"), "{e}");
    }

    #[test]
    fn a_length_within_the_bytes_left_reads_back() {
        let mut bytes = Vec::new();
        let mut w = StateWriter::new(&mut bytes);
        w.f64s(&[1.0, 2.0]);
        w.bytes(b"ok");
        let mut r = StateReader::new(&bytes);
        assert_eq!(r.f64s_vec("numbers").unwrap(), vec![1.0, 2.0]);
        assert_eq!(r.bytes().unwrap(), b"ok");
        assert_eq!(r.remaining(), 0);
    }
}
