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

/// Allowed-state masks per function (FMI 2.0 CS state table, §4.2.4, as the Modelica
/// Association's FMI 2.0 SDK (FMUSDK) encodes it; checked row by row by the test
/// `masks_match_the_fmi2_co_simulation_state_table`). The layer has no StepInProgress (every
/// step completes synchronously) and never enters StepCanceled; it leaves the Fatal state
/// unreachable from block errors (only fmi2Error is returned). fmi2FreeInstance, a void
/// function, frees in every state (the table allows all but StepInProgress and Fatal; a
/// master that frees there still gets its memory back). fmi2Terminate is legal in
/// StepComplete, StepFailed (after the fmi2Discard of a termination request) and StepCanceled;
/// not in Instantiated, InitializationMode, Terminated or Error, where it is refused as an
/// illegal call sequence (FMUSDK and the standard agree; the FMI Compliance Checker calls it
/// after an fmi2Error anyway, and gets fmi2Error).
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
    /// fmi2Set* as the layer accepts it: [`SET`], and also StepFailed after the block asked to
    /// terminate, where the values are ignored (a deliberate tolerance, see
    /// [`super::Instance::set_values`]); StepFailed for any other reason stays illegal.
    pub const SET_TOLERATED: u32 = SET | SF;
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
    /// An fmi2Set* after the termination request was ignored and warned about (once per
    /// instance until fmi2Reset).
    pub warned_set_after_terminate: bool,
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
            warned_set_after_terminate: false,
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
        self.warned_set_after_terminate = false;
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
            // After a termination request: what step mode allows (the values are ignored).
            ModelState::StepFailed => self.core.terminate_requested && def.settable_after_init(),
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
    ///
    /// **Tolerance after a termination request.** Once the block has asked to end the run
    /// (fmi2DoStep returned fmi2Discard with fmi2Terminated true, state StepFailed), FMI 2.0
    /// allows no fmi2Set*; some masters (OMSimulator) end the run on the fmi2Discard and still
    /// transfer the connections once more, setting this FMU's inputs. Refusing moves the
    /// instance to the Error state, where fmi2Terminate is illegal too, and such a master then
    /// fails its teardown. So a set of variables that would be settable in step mode (inputs,
    /// tunable parameters) is accepted there and ignored: the values are not stored, the
    /// outputs stay those at the last successful time, the call returns fmi2OK (OMSimulator
    /// treats any other status as a failure), and the first such call of the instance logs one
    /// warning. A set the step mode would refuse (an output, a fixed parameter, an unknown
    /// reference) is still an error.
    pub fn set_values<T: Copy>(
        &mut self,
        func: &str,
        ty: VarType,
        vrs: &[u32],
        values: &[T],
        write: impl Fn(&mut Self, u32, T) -> Result<(), &'static str>,
    ) -> fmi2Status {
        use crate::variables::access;
        let ignored = self.core.state == ModelState::StepFailed;
        if ignored && !self.core.terminate_requested {
            return self.fail(
                func,
                format_args!("illegal call sequence in state {:?}", self.core.state),
            );
        }
        let allowed = match self.core.state {
            ModelState::Instantiated | ModelState::InitializationMode => {
                access::SETTABLE_BEFORE_INIT
            }
            ModelState::StepComplete | ModelState::StepFailed => access::SETTABLE_AFTER_INIT,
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
        if ignored {
            if !self.warned_set_after_terminate && !vrs.is_empty() {
                self.warned_set_after_terminate = true;
                let first = self
                    .core
                    .vars
                    .definition(self.model, ty, vrs[0])
                    .map_or("?", |d| d.name);
                self.log.warning(format_args!(
                    "{func} ('{first}'{}) after this FMU asked to end the simulation at t = {} s \
                     (fmi2DoStep returned fmi2Discard, fmi2Terminated is true): the values are \
                     ignored and the outputs stay those of t = {} s; a deliberate tolerance for \
                     masters that still set inputs after the request (FMI 2.0 allows no \
                     fmi2Set* then); later ones are ignored without a message",
                    if vrs.len() > 1 {
                        format!(" and {} more", vrs.len() - 1)
                    } else {
                        String::new()
                    },
                    self.core.time_s,
                    self.core.time_s
                ));
            }
            return fmi2Status::fmi2OK;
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

#[cfg(test)]
mod tests {
    use super::ModelState::*;
    use super::mask;

    /// The FMI 2.0 Co-Simulation calling-sequence table (§4.2.4), one row per function: the
    /// states where the call is allowed, among Instantiated, InitializationMode, StepComplete,
    /// StepFailed, StepCanceled, Terminated, Error (StepInProgress does not exist here; in Fatal
    /// nothing is allowed). Rows transcribed from the standard's table, as FMUSDK 2.0 encodes
    /// it (its MASK_fmi2* for the Co-Simulation states).
    #[test]
    fn masks_match_the_fmi2_co_simulation_state_table() {
        let bits = |states: &[super::ModelState]| states.iter().fold(0, |m, &s| m | s as u32);
        let all_but_fatal = bits(&[
            Instantiated,
            InitializationMode,
            StepComplete,
            StepFailed,
            StepCanceled,
            Terminated,
            Error,
        ]);
        let rows: &[(&str, u32, u32)] = &[
            (
                "fmi2SetDebugLogging",
                mask::SET_DEBUG_LOGGING,
                all_but_fatal,
            ),
            (
                "fmi2SetupExperiment",
                mask::SETUP_EXPERIMENT,
                bits(&[Instantiated]),
            ),
            (
                "fmi2EnterInitializationMode",
                mask::ENTER_INITIALIZATION_MODE,
                bits(&[Instantiated]),
            ),
            (
                "fmi2ExitInitializationMode",
                mask::EXIT_INITIALIZATION_MODE,
                bits(&[InitializationMode]),
            ),
            (
                "fmi2Terminate",
                mask::TERMINATE,
                bits(&[StepComplete, StepFailed]),
            ),
            ("fmi2Reset", mask::RESET, all_but_fatal),
            (
                "fmi2Get{Real,Integer,Boolean,String}",
                mask::GET,
                bits(&[
                    InitializationMode,
                    StepComplete,
                    StepFailed,
                    StepCanceled,
                    Terminated,
                    Error,
                ]),
            ),
            (
                "fmi2Set{Real,Integer,Boolean,String}",
                mask::SET,
                bits(&[Instantiated, InitializationMode, StepComplete]),
            ),
            (
                "fmi2{Get,Set,Free}FMUstate, (De)Serialize",
                mask::FMU_STATE,
                all_but_fatal,
            ),
            (
                "fmi2GetDirectionalDerivative",
                mask::GET_DIRECTIONAL_DERIVATIVE,
                bits(&[
                    InitializationMode,
                    StepComplete,
                    StepFailed,
                    StepCanceled,
                    Terminated,
                    Error,
                ]),
            ),
            (
                "fmi2SetRealInputDerivatives",
                mask::SET_REAL_INPUT_DERIVATIVES,
                bits(&[Instantiated, InitializationMode, StepComplete]),
            ),
            (
                "fmi2GetRealOutputDerivatives",
                mask::GET_REAL_OUTPUT_DERIVATIVES,
                bits(&[StepComplete, StepFailed, StepCanceled, Terminated, Error]),
            ),
            ("fmi2DoStep", mask::DO_STEP, bits(&[StepComplete])),
            // Only in StepInProgress, which the layer never enters.
            ("fmi2CancelStep", mask::CANCEL_STEP, 0),
            (
                "fmi2Get*Status",
                mask::GET_STATUS,
                bits(&[StepComplete, StepFailed, StepCanceled, Terminated]),
            ),
        ];
        // StepCanceled is left out of the comparison: the layer never enters it (no
        // asynchronous steps), and where it accepts a call there (fmi2Terminate, fmi2Get*Status)
        // nothing can reach it.
        let reachable = !(StepCanceled as u32);
        for &(name, ours, standard) in rows {
            assert_eq!(
                ours & reachable,
                standard & reachable,
                "{name}: allowed states differ from the table"
            );
        }
        // The one deliberate extension: fmi2Set* reaches the instance in StepFailed too, which
        // ignores the values after a termination request and refuses them otherwise.
        assert_eq!(mask::SET_TOLERATED, mask::SET | StepFailed as u32);
        // Nothing is allowed in Fatal.
        for &(name, ours, _) in rows {
            assert_eq!(ours & Fatal as u32, 0, "{name} allowed in Fatal");
        }
    }
}
