//! One FMU instance: the state machine of FMI 2.0 Co-Simulation (§4.2.4) around a [`Block`].
//!
//! Safe Rust only; `abi` turns C calls into calls of these methods. Each method returns the
//! fmi2Status to hand back, having logged the reason of any non-OK status.

use std::path::PathBuf;

use crate::block::{Block, BlockError, Context, StepOutcome};
use crate::logger::Logger;
use crate::model::{ModelInfo, VarDef, VarType};
use crate::types::fmi2Status;
use crate::variables::Variables;

/// Instance states of FMI 2.0 CS, as bits so each function can name its allowed set.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[repr(u32)]
pub enum ModelState {
    Instantiated = 1 << 0,
    InitializationMode = 1 << 1,
    StepComplete = 1 << 2,
    StepFailed = 1 << 3,
    StepCanceled = 1 << 4,
    Terminated = 1 << 5,
    Error = 1 << 6,
    Fatal = 1 << 7,
}

impl ModelState {
    pub(crate) fn to_byte(self) -> u8 {
        (self as u32).trailing_zeros() as u8
    }
    pub(crate) fn from_byte(byte: u8) -> Option<Self> {
        use ModelState::*;
        [
            Instantiated,
            InitializationMode,
            StepComplete,
            StepFailed,
            StepCanceled,
            Terminated,
            Error,
            Fatal,
        ]
        .get(byte as usize)
        .copied()
    }
}

/// Allowed-state masks per function (FMI 2.0 CS state table).
pub mod mask {
    use super::ModelState::*;
    const I: u32 = Instantiated as u32;
    const IM: u32 = InitializationMode as u32;
    const SC: u32 = StepComplete as u32;
    const SF: u32 = StepFailed as u32;
    const SX: u32 = StepCanceled as u32;
    const T: u32 = Terminated as u32;
    const E: u32 = Error as u32;
    pub const SET_DEBUG_LOGGING: u32 = I | IM | SC | SF | SX | T | E;
    pub const SETUP_EXPERIMENT: u32 = I;
    pub const ENTER_INITIALIZATION_MODE: u32 = I;
    pub const EXIT_INITIALIZATION_MODE: u32 = IM;
    pub const TERMINATE: u32 = SC | SF | SX;
    pub const RESET: u32 = I | IM | SC | SF | SX | T | E;
    pub const GET: u32 = IM | SC | SF | SX | T | E;
    pub const SET: u32 = I | IM | SC;
    pub const FMU_STATE: u32 = I | IM | SC | SF | SX | T | E;
    pub const GET_DIRECTIONAL_DERIVATIVE: u32 = IM | SC | SF | SX | T | E;
    pub const SET_REAL_INPUT_DERIVATIVES: u32 = I | IM | SC;
    pub const GET_REAL_OUTPUT_DERIVATIVES: u32 = SC | SF | SX | T | E;
    pub const DO_STEP: u32 = SC;
    /// fmi2CancelStep is only legal while an asynchronous step is pending: never here.
    pub const CANCEL_STEP: u32 = 0;
    pub const GET_STATUS: u32 = SC | SF | SX | T;
}

/// The part of an instance an FMU state copies.
#[derive(Clone)]
pub struct Core<B> {
    pub state: ModelState,
    /// Current communication time (s).
    pub time_s: f64,
    pub start_time_s: f64,
    pub stop_time_s: Option<f64>,
    pub vars: Variables,
    pub block: B,
    /// Inputs, parameters or time changed since outputs were last calculated.
    pub outputs_stale: bool,
    /// Parameters changed since `Block::initialize` last ran (or it never ran).
    pub needs_initialize: bool,
    /// The block asked to end the simulation.
    pub terminate_requested: bool,
}

impl<B> Core<B> {
    pub(crate) fn new(vars: Variables, block: B) -> Self {
        Core {
            state: ModelState::Instantiated,
            time_s: 0.0,
            start_time_s: 0.0,
            stop_time_s: None,
            vars,
            block,
            outputs_stale: true,
            needs_initialize: true,
            terminate_requested: false,
        }
    }
}

pub struct Instance<B> {
    pub model: &'static ModelInfo,
    pub name: String,
    pub resources_dir: Option<PathBuf>,
    pub log: Logger,
    pub start_vars: Variables,
    pub core: Core<B>,
}

/// Communication points closer than this (relative to |t|, at least 1 s) are the same time.
pub const TIME_TOLERANCE_RELATIVE: f64 = 1e-9;

impl<B: Block> Instance<B> {
    pub fn new(
        model: &'static ModelInfo,
        name: String,
        resources_dir: Option<PathBuf>,
        log: Logger,
    ) -> Result<Self, BlockError> {
        let start_vars = Variables::from_model(model);
        let block = B::instantiate(&Context {
            instance_name: &name,
            resources_dir: resources_dir.as_deref(),
            log: &log,
            start_time_s: 0.0,
            stop_time_s: None,
        })?;
        Ok(Instance {
            model,
            name,
            resources_dir,
            log,
            core: Core::new(start_vars.clone(), block),
            start_vars,
        })
    }

    fn context(&self) -> Context<'_> {
        Context {
            instance_name: &self.name,
            resources_dir: self.resources_dir.as_deref(),
            log: &self.log,
            start_time_s: self.core.start_time_s,
            stop_time_s: self.core.stop_time_s,
        }
    }

    /// Logs `func: message` as an error and returns fmi2Error.
    pub fn fail(&self, func: &str, message: std::fmt::Arguments<'_>) -> fmi2Status {
        self.log.error(format_args!("{func}: {message}"));
        fmi2Status::fmi2Error
    }

    pub fn setup_experiment(&mut self, start_s: f64, stop_s: Option<f64>) -> fmi2Status {
        if !start_s.is_finite() || stop_s.is_some_and(|stop| stop.is_nan() || stop < start_s) {
            return self.fail(
                "fmi2SetupExperiment",
                format_args!("invalid time range: start {start_s} s, stop {stop_s:?} s"),
            );
        }
        self.core.start_time_s = start_s;
        self.core.stop_time_s = stop_s;
        self.core.time_s = start_s;
        fmi2Status::fmi2OK
    }

    pub fn enter_initialization_mode(&mut self) -> fmi2Status {
        self.core.state = ModelState::InitializationMode;
        fmi2Status::fmi2OK
    }

    /// Runs `Block::initialize` if the parameters changed since it last ran.
    fn ensure_initialized(&mut self, func: &str) -> fmi2Status {
        if !self.core.needs_initialize {
            return fmi2Status::fmi2OK;
        }
        let ctx = Context {
            instance_name: &self.name,
            resources_dir: self.resources_dir.as_deref(),
            log: &self.log,
            start_time_s: self.core.start_time_s,
            stop_time_s: self.core.stop_time_s,
        };
        match self.core.block.initialize(&mut self.core.vars, &ctx) {
            Ok(()) => {
                self.core.needs_initialize = false;
                self.core.outputs_stale = true;
                fmi2Status::fmi2OK
            }
            Err(e) => self.fail(func, format_args!("initialization failed: {e}")),
        }
    }

    pub fn exit_initialization_mode(&mut self) -> fmi2Status {
        let status = self.ensure_initialized("fmi2ExitInitializationMode");
        if status == fmi2Status::fmi2OK {
            self.core.state = ModelState::StepComplete;
            self.log
                .event(format_args!("initialized at t = {} s", self.core.time_s));
        }
        status
    }

    pub fn terminate(&mut self) -> fmi2Status {
        self.core.state = ModelState::Terminated;
        fmi2Status::fmi2OK
    }

    pub fn reset(&mut self) -> fmi2Status {
        let block = match B::instantiate(&self.context()) {
            Ok(block) => block,
            Err(e) => return self.fail("fmi2Reset", format_args!("re-instantiation failed: {e}")),
        };
        self.core = Core::new(self.start_vars.clone(), block);
        self.log.event(format_args!("reset to start values"));
        fmi2Status::fmi2OK
    }

    /// Brings outputs up to date before a get (initialization mode and step mode only; in
    /// failed/terminated/error states the last values are returned as they are).
    pub fn refresh_outputs(&mut self, func: &str) -> fmi2Status {
        match self.core.state {
            ModelState::InitializationMode => {
                let status = self.ensure_initialized(func);
                if status != fmi2Status::fmi2OK {
                    return status;
                }
            }
            ModelState::StepComplete => {}
            _ => return fmi2Status::fmi2OK,
        }
        if !self.core.outputs_stale {
            return fmi2Status::fmi2OK;
        }
        let ctx = Context {
            instance_name: &self.name,
            resources_dir: self.resources_dir.as_deref(),
            log: &self.log,
            start_time_s: self.core.start_time_s,
            stop_time_s: self.core.stop_time_s,
        };
        match self
            .core
            .block
            .calculate_outputs(&mut self.core.vars, self.core.time_s, &ctx)
        {
            Ok(()) => {
                self.core.outputs_stale = false;
                fmi2Status::fmi2OK
            }
            Err(e) => self.fail(
                func,
                format_args!(
                    "calculating outputs at t = {} s failed: {e}",
                    self.core.time_s
                ),
            ),
        }
    }

    /// Looks up a variable to read; an unknown reference is an error naming it.
    pub fn readable(
        &self,
        func: &str,
        ty: VarType,
        vr: u32,
    ) -> Result<&'static VarDef, fmi2Status> {
        self.core
            .vars
            .definition(self.model, ty, vr)
            .ok_or_else(|| {
                self.fail(
                    func,
                    format_args!("no {ty:?} variable has value reference {vr}"),
                )
            })
    }

    /// Looks up a variable to write and checks that the current state allows setting it.
    pub fn writable(
        &self,
        func: &str,
        ty: VarType,
        vr: u32,
    ) -> Result<&'static VarDef, fmi2Status> {
        let def = self.readable(func, ty, vr)?;
        let allowed = match self.core.state {
            ModelState::Instantiated | ModelState::InitializationMode => def.settable_before_init(),
            ModelState::StepComplete => def.settable_after_init(),
            _ => false,
        };
        if allowed {
            Ok(def)
        } else {
            Err(self.fail(
                func,
                format_args!(
                    "variable '{}' (vr {vr}, causality {:?}, variability {:?}) cannot be set in state {:?}",
                    def.name, def.causality, def.variability, self.core.state
                ),
            ))
        }
    }

    /// Bookkeeping after a successful set of a variable with these
    /// [`crate::variables::access`] bits: the outputs depend on it; a non-input set before the
    /// step mode needs the block initialized again.
    fn note_set(&mut self, access_bits: u8) {
        self.core.outputs_stale = true;
        if access_bits & crate::variables::access::INPUT == 0
            && self.core.state != ModelState::StepComplete
        {
            self.core.needs_initialize = true;
        }
    }

    /// fmi2Get* after the pointers are slices: refresh the outputs, then copy each value by
    /// reference (`read`); an unknown reference is an error naming it.
    pub fn get_values<T>(
        &mut self,
        func: &str,
        ty: VarType,
        vrs: &[u32],
        out: &mut [T],
        read: impl Fn(&Self, u32) -> T,
    ) -> fmi2Status {
        let status = self.refresh_outputs(func);
        if status != fmi2Status::fmi2OK {
            return status;
        }
        for (&r, slot) in vrs.iter().zip(out.iter_mut()) {
            if self.core.vars.access_of(ty, r) == 0 {
                // The slow path only to name the reference in the error.
                if let Err(status) = self.readable(func, ty, r) {
                    return status;
                }
            }
            *slot = read(self, r);
        }
        fmi2Status::fmi2OK
    }

    /// fmi2Set* after the pointers are slices: every reference is checked first (nothing is
    /// written on error), then each value is stored (`write`) and its change noted.
    pub fn set_values<T: Copy>(
        &mut self,
        func: &str,
        ty: VarType,
        vrs: &[u32],
        values: &[T],
        write: impl Fn(&mut Self, u32, T) -> Result<(), &'static str>,
    ) -> fmi2Status {
        use crate::variables::access;
        let allowed = match self.core.state {
            ModelState::Instantiated | ModelState::InitializationMode => {
                access::SETTABLE_BEFORE_INIT
            }
            ModelState::StepComplete => access::SETTABLE_AFTER_INIT,
            _ => 0,
        };
        for &r in vrs {
            if self.core.vars.access_of(ty, r) & allowed == 0 {
                // The slow path names the variable and says why.
                if let Err(status) = self.writable(func, ty, r) {
                    return status;
                }
            }
        }
        for (&r, &v) in vrs.iter().zip(values) {
            if let Err(why) = write(self, r, v) {
                return self.fail(func, format_args!("value for vr {r}: {why}"));
            }
            self.note_set(self.core.vars.access_of(ty, r));
        }
        fmi2Status::fmi2OK
    }

    /// fmi2GetReal on slices of equal length.
    pub fn get_reals(&mut self, vrs: &[u32], out: &mut [f64]) -> fmi2Status {
        self.get_values("fmi2GetReal", VarType::Real, vrs, out, |i, r| {
            i.core.vars.reals[r as usize]
        })
    }

    /// fmi2GetInteger on slices of equal length.
    pub fn get_integers(&mut self, vrs: &[u32], out: &mut [i32]) -> fmi2Status {
        self.get_values("fmi2GetInteger", VarType::Integer, vrs, out, |i, r| {
            i.core.vars.integers[r as usize]
        })
    }

    /// fmi2GetBoolean on slices of equal length (fmi2Boolean: 0 or 1).
    pub fn get_booleans(&mut self, vrs: &[u32], out: &mut [i32]) -> fmi2Status {
        self.get_values("fmi2GetBoolean", VarType::Boolean, vrs, out, |i, r| {
            i32::from(i.core.vars.booleans[r as usize])
        })
    }

    /// fmi2GetString of one variable: its value, valid until the variable is set again.
    pub fn get_string(&mut self, vr: u32) -> Result<&std::ffi::CStr, fmi2Status> {
        let mut found = [false];
        let status = self.get_values(
            "fmi2GetString",
            VarType::String,
            &[vr],
            &mut found,
            |_, _| true,
        );
        if status != fmi2Status::fmi2OK {
            return Err(status);
        }
        Ok(self.core.vars.c_string(vr))
    }

    /// fmi2SetReal on slices of equal length.
    pub fn set_reals(&mut self, vrs: &[u32], values: &[f64]) -> fmi2Status {
        self.set_values("fmi2SetReal", VarType::Real, vrs, values, |i, r, v| {
            i.core.vars.reals[r as usize] = v;
            Ok(())
        })
    }

    /// fmi2SetInteger on slices of equal length.
    pub fn set_integers(&mut self, vrs: &[u32], values: &[i32]) -> fmi2Status {
        self.set_values(
            "fmi2SetInteger",
            VarType::Integer,
            vrs,
            values,
            |i, r, v| {
                i.core.vars.integers[r as usize] = v;
                Ok(())
            },
        )
    }

    /// fmi2SetBoolean on slices of equal length (any nonzero fmi2Boolean is true).
    pub fn set_booleans(&mut self, vrs: &[u32], values: &[i32]) -> fmi2Status {
        self.set_values(
            "fmi2SetBoolean",
            VarType::Boolean,
            vrs,
            values,
            |i, r, v| {
                i.core.vars.booleans[r as usize] = v != 0;
                Ok(())
            },
        )
    }

    /// fmi2SetString of one variable (allocates: parameters, not per step).
    pub fn set_string(&mut self, vr: u32, value: &std::ffi::CStr) -> fmi2Status {
        self.set_values(
            "fmi2SetString",
            VarType::String,
            &[vr],
            &[()],
            |i, r, ()| {
                if value.to_str().is_err() {
                    return Err("not UTF-8");
                }
                i.core.vars.set_c_string(r, value);
                Ok(())
            },
        )
    }

    pub fn do_step(&mut self, current_s: f64, step_s: f64) -> fmi2Status {
        let func = "fmi2DoStep";
        if step_s.is_nan() || step_s <= 0.0 || !step_s.is_finite() {
            return self.fail(
                func,
                format_args!("communication step size {step_s} s is not > 0"),
            );
        }
        let tolerance = TIME_TOLERANCE_RELATIVE * current_s.abs().max(1.0);
        if !current_s.is_finite() || (current_s - self.core.time_s).abs() > tolerance {
            return self.fail(
                func,
                format_args!(
                    "currentCommunicationPoint {current_s} s differs from the instance's time {} s",
                    self.core.time_s
                ),
            );
        }
        let ctx = Context {
            instance_name: &self.name,
            resources_dir: self.resources_dir.as_deref(),
            log: &self.log,
            start_time_s: self.core.start_time_s,
            stop_time_s: self.core.stop_time_s,
        };
        let outcome = self
            .core
            .block
            .do_step(&mut self.core.vars, current_s, step_s, &ctx);
        match outcome {
            Ok(outcome) => {
                self.core.time_s = current_s + step_s;
                self.core.outputs_stale = true;
                match outcome {
                    StepOutcome::Continue => fmi2Status::fmi2OK,
                    StepOutcome::Terminate => {
                        // The step itself succeeded: the outputs at t + h (the last successful
                        // time) are what fmi2Get* returns from now on (FMI 2.0 §4.2.3), so
                        // compute them before entering StepFailed, where they are frozen.
                        let status = self.refresh_outputs(func);
                        if status != fmi2Status::fmi2OK {
                            return status;
                        }
                        self.core.terminate_requested = true;
                        self.core.state = ModelState::StepFailed;
                        // A normal end, not a problem: a life-cycle event (the status the
                        // master acts on is the return value).
                        self.log.event(format_args!(
                            "{func}: the block requests termination at t = {} s",
                            self.core.time_s
                        ));
                        fmi2Status::fmi2Discard
                    }
                }
            }
            Err(e) => self.fail(
                func,
                format_args!("step from t = {current_s} s by {step_s} s failed: {e}"),
            ),
        }
    }

    /// A block for a deserialised state: fresh, initialised from the saved parameters if the
    /// saved state was past initialisation, then given its saved internal state.
    pub fn rebuild_block(&self, saved: &Core<Vec<u8>>) -> Result<B, BlockError> {
        let ctx = Context {
            instance_name: &self.name,
            resources_dir: self.resources_dir.as_deref(),
            log: &self.log,
            start_time_s: saved.start_time_s,
            stop_time_s: saved.stop_time_s,
        };
        let mut block = B::instantiate(&ctx)?;
        if !saved.needs_initialize {
            // Initialise on a scratch copy: the saved values are restored as they were.
            let mut scratch = saved.vars.clone();
            block.initialize(&mut scratch, &ctx)?;
        }
        let mut reader = crate::block::StateReader::new(&saved.block);
        block.load_state(&mut reader)?;
        if reader.remaining() != 0 {
            return Err(BlockError::new(format!(
                "{} bytes of block state left unread",
                reader.remaining()
            )));
        }
        Ok(block)
    }
}
