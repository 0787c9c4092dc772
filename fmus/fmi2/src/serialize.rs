//! The byte format of a serialised FMU state (fmi2SerializeFMUstate).
//!
//! Layout, little-endian: magic `RSFMI2ST`; format version (u32); the model GUID (u32 length
//! and UTF-8 bytes); instance state (u8); time and start time (f64); stop time (u8 flag and
//! f64); flags outputs-stale, needs-initialize, terminate-requested (u8 each); the value store
//! per type (u32 count and values; strings as u32 length and bytes); the block's own state
//! (u32 length and bytes). Deserialising checks magic, version, GUID, every count against
//! this model and that nothing is left over, so a state of another FMU or version is refused.

use std::ffi::CString;

use crate::block::{Block, StateReader, StateWriter};
use crate::instance::{Core, ModelState};
use crate::model::ModelInfo;
use crate::variables::Variables;

const MAGIC: &[u8; 8] = b"RSFMI2ST";
const FORMAT_VERSION: u32 = 1;

pub fn serialize<B: Block>(model: &ModelInfo, core: &Core<B>) -> Vec<u8> {
    let mut bytes = Vec::new();
    bytes.extend_from_slice(MAGIC);
    let mut w = StateWriter::new(&mut bytes);
    w.u32(FORMAT_VERSION);
    w.bytes(model.guid.as_bytes());
    w.bytes(&[core.state.to_byte()]);
    w.f64(core.time_s);
    w.f64(core.start_time_s);
    w.bool(core.stop_time_s.is_some());
    w.f64(core.stop_time_s.unwrap_or(0.0));
    w.bool(core.outputs_stale);
    w.bool(core.needs_initialize);
    w.bool(core.terminate_requested);
    let vars = &core.vars;
    w.f64s(&vars.reals);
    w.u32(vars.integers.len() as u32);
    for &x in &vars.integers {
        w.i32(x);
    }
    w.u32(vars.booleans.len() as u32);
    for &x in &vars.booleans {
        w.bool(x);
    }
    w.u32(vars.strings.len() as u32);
    for s in &vars.strings {
        w.bytes(s.as_bytes());
    }
    let mut block_bytes = Vec::new();
    core.block
        .save_state(&mut StateWriter::new(&mut block_bytes));
    let mut w = StateWriter::new(&mut bytes);
    w.bytes(&block_bytes);
    bytes
}

/// Parses a serialised state; `shape` is a store of this model (gives the expected counts).
/// The block state comes back as bytes for `Instance::rebuild_block`.
pub fn deserialize(
    model: &ModelInfo,
    shape: &Variables,
    bytes: &[u8],
) -> Result<Core<Vec<u8>>, String> {
    let body = bytes
        .strip_prefix(MAGIC.as_slice())
        .ok_or("not a serialized FMU state of this layer (bad magic)")?;
    let mut r = StateReader::new(body);
    let e = |err: crate::block::BlockError| err.0;
    let version = r.u32().map_err(e)?;
    if version != FORMAT_VERSION {
        return Err(format!(
            "serialized FMU state has format version {version}, this FMU reads {FORMAT_VERSION}"
        ));
    }
    let guid = r.bytes().map_err(e)?;
    if guid != model.guid.as_bytes() {
        return Err(format!(
            "serialized FMU state belongs to GUID '{}', this FMU is '{}'",
            String::from_utf8_lossy(guid),
            model.guid
        ));
    }
    let state_byte = r.bytes().map_err(e)?;
    let state = state_byte
        .first()
        .and_then(|&b| ModelState::from_byte(b))
        .filter(|_| state_byte.len() == 1)
        .ok_or("serialized FMU state has an invalid instance state")?;
    let time_s = r.f64().map_err(e)?;
    let start_time_s = r.f64().map_err(e)?;
    let has_stop = r.bool().map_err(e)?;
    let stop = r.f64().map_err(e)?;
    // Times that are not finite would be stepped from (a NaN time passes every comparison
    // with a communication point): such a state is refused.
    for (what, t) in [("time", time_s), ("start time", start_time_s)]
        .into_iter()
        .chain(has_stop.then_some(("stop time", stop)))
    {
        if !t.is_finite() {
            return Err(format!(
                "serialized FMU state has a {what} of {t} s, not a finite time"
            ));
        }
    }
    let outputs_stale = r.bool().map_err(e)?;
    let needs_initialize = r.bool().map_err(e)?;
    let terminate_requested = r.bool().map_err(e)?;

    let mut vars = shape.clone();
    r.f64s_into(&mut vars.reals).map_err(e)?;
    let count = |r: &mut StateReader<'_>, want: usize, what: &str| -> Result<(), String> {
        let n = r.u32().map_err(e)? as usize;
        if n == want {
            Ok(())
        } else {
            Err(format!(
                "serialized FMU state holds {n} {what} values, this FMU has {want}"
            ))
        }
    };
    count(&mut r, vars.integers.len(), "Integer")?;
    for x in &mut vars.integers {
        *x = r.i32().map_err(e)?;
    }
    count(&mut r, vars.booleans.len(), "Boolean")?;
    for x in &mut vars.booleans {
        *x = r.bool().map_err(e)?;
    }
    count(&mut r, vars.strings.len(), "String")?;
    for x in &mut vars.strings {
        let raw = r.bytes().map_err(e)?;
        if std::str::from_utf8(raw).is_err() {
            return Err("serialized FMU state has a string that is not UTF-8".into());
        }
        *x = CString::new(raw).map_err(|_| "serialized FMU state has a string with NUL")?;
    }
    let block = r.bytes().map_err(e)?.to_vec();
    if r.remaining() != 0 {
        return Err(format!(
            "serialized FMU state has {} trailing bytes",
            r.remaining()
        ));
    }
    Ok(Core {
        state,
        time_s,
        start_time_s,
        stop_time_s: has_stop.then_some(stop),
        vars,
        block,
        outputs_stale,
        needs_initialize,
        terminate_requested,
    })
}
