//! The value store: every variable's current value, by type and value reference.
//!
//! Owned by the layer; blocks read inputs/parameters and write outputs through the typed
//! references the code generator emits (`vr::Q[2]`). Values are held in one dense array per
//! type indexed by value reference, so a get/set is an index, never a search or an allocation.

use std::ffi::{CStr, CString};

use crate::model::{BooleanRef, IntegerRef, ModelInfo, RealRef, Start, StringRef, VarDef, VarType};

/// Marks a value reference that names no variable of that type.
const NO_VARIABLE: u32 = u32::MAX;
/// Largest value reference the dense store accepts (the generator refuses larger ones).
pub const MAX_VALUE_REFERENCE: u32 = 1 << 20;

#[derive(Debug, Clone, PartialEq)]
pub struct Variables {
    pub(crate) reals: Vec<f64>,
    pub(crate) integers: Vec<i32>,
    pub(crate) booleans: Vec<bool>,
    /// Stored as C strings so that fmi2GetString hands out pointers without copying.
    pub(crate) strings: Vec<CString>,
    /// Per type, value reference → index into `ModelInfo::variables` (first of any aliases).
    real_defs: Vec<u32>,
    integer_defs: Vec<u32>,
    boolean_defs: Vec<u32>,
    string_defs: Vec<u32>,
    /// Per type, value reference → [`access`] bits of its definition (0: no variable), so that
    /// every fmi2Get*/fmi2Set* checks a value reference with one load.
    access: [Vec<u8>; 4],
}

/// Bits of [`Variables::access_of`].
pub mod access {
    /// A variable of that type has this value reference.
    pub const EXISTS: u8 = 1;
    /// fmi2Set* may write it before and during initialization.
    pub const SETTABLE_BEFORE_INIT: u8 = 2;
    /// fmi2Set* may write it in step mode.
    pub const SETTABLE_AFTER_INIT: u8 = 4;
    /// It is an input (setting it needs no re-initialization).
    pub const INPUT: u8 = 8;
}

fn type_index(ty: VarType) -> usize {
    match ty {
        VarType::Real => 0,
        VarType::Integer => 1,
        VarType::Boolean => 2,
        VarType::String => 3,
    }
}

impl Variables {
    /// A store holding every variable's start value (0 / false / "" where the XML gives none).
    pub fn from_model(model: &ModelInfo) -> Self {
        let size = |ty: VarType| {
            model
                .variables
                .iter()
                .filter(|v| v.var_type == ty)
                .map(|v| v.value_reference as usize + 1)
                .max()
                .unwrap_or(0)
        };
        let mut store = Variables {
            reals: vec![0.0; size(VarType::Real)],
            integers: vec![0; size(VarType::Integer)],
            booleans: vec![false; size(VarType::Boolean)],
            strings: vec![CString::default(); size(VarType::String)],
            real_defs: vec![NO_VARIABLE; size(VarType::Real)],
            integer_defs: vec![NO_VARIABLE; size(VarType::Integer)],
            boolean_defs: vec![NO_VARIABLE; size(VarType::Boolean)],
            string_defs: vec![NO_VARIABLE; size(VarType::String)],
            access: [
                vec![0; size(VarType::Real)],
                vec![0; size(VarType::Integer)],
                vec![0; size(VarType::Boolean)],
                vec![0; size(VarType::String)],
            ],
        };
        for (index, def) in model.variables.iter().enumerate() {
            let vr = def.value_reference as usize;
            let defs = match def.var_type {
                VarType::Real => &mut store.real_defs,
                VarType::Integer => &mut store.integer_defs,
                VarType::Boolean => &mut store.boolean_defs,
                VarType::String => &mut store.string_defs,
            };
            if defs[vr] == NO_VARIABLE {
                defs[vr] = index as u32;
                let bit = |yes: bool, b: u8| if yes { b } else { 0 };
                store.access[type_index(def.var_type)][vr] = access::EXISTS
                    | bit(def.settable_before_init(), access::SETTABLE_BEFORE_INIT)
                    | bit(def.settable_after_init(), access::SETTABLE_AFTER_INIT)
                    | bit(
                        def.causality == crate::model::Causality::Input,
                        access::INPUT,
                    );
            }
            match def.start {
                Start::Real(x) => store.reals[vr] = x,
                Start::Integer(x) => store.integers[vr] = x,
                Start::Boolean(x) => store.booleans[vr] = x,
                // Start strings come from XML text, which cannot hold NUL.
                Start::String(s) => store.strings[vr] = CString::new(s).unwrap_or_default(),
                Start::None => {}
            }
        }
        store
    }

    /// The [`access`] bits of the variable of type `ty` with value reference `vr` (0: none).
    #[inline]
    pub fn access_of(&self, ty: VarType, vr: u32) -> u8 {
        self.access[type_index(ty)]
            .get(vr as usize)
            .copied()
            .unwrap_or(0)
    }

    /// The definition of the variable of type `ty` with value reference `vr`, if any.
    pub fn definition<'m>(&self, model: &'m ModelInfo, ty: VarType, vr: u32) -> Option<&'m VarDef> {
        let defs = match ty {
            VarType::Real => &self.real_defs,
            VarType::Integer => &self.integer_defs,
            VarType::Boolean => &self.boolean_defs,
            VarType::String => &self.string_defs,
        };
        match defs.get(vr as usize) {
            Some(&index) if index != NO_VARIABLE => model.variables.get(index as usize),
            _ => None,
        }
    }

    pub fn real(&self, r: RealRef) -> f64 {
        self.reals[r.0 as usize]
    }
    pub fn set_real(&mut self, r: RealRef, value: f64) {
        self.reals[r.0 as usize] = value;
    }
    /// Reads a vector variable (`vr::Q` → `[f64; 7]`).
    pub fn reals<const N: usize>(&self, refs: &[RealRef; N]) -> [f64; N] {
        refs.map(|r| self.real(r))
    }
    /// Writes a vector variable.
    pub fn set_reals<const N: usize>(&mut self, refs: &[RealRef; N], values: &[f64; N]) {
        for (r, &v) in refs.iter().zip(values) {
            self.set_real(*r, v);
        }
    }

    pub fn integer(&self, r: IntegerRef) -> i32 {
        self.integers[r.0 as usize]
    }
    pub fn set_integer(&mut self, r: IntegerRef, value: i32) {
        self.integers[r.0 as usize] = value;
    }
    pub fn integers<const N: usize>(&self, refs: &[IntegerRef; N]) -> [i32; N] {
        refs.map(|r| self.integer(r))
    }
    pub fn set_integers<const N: usize>(&mut self, refs: &[IntegerRef; N], values: &[i32; N]) {
        for (r, &v) in refs.iter().zip(values) {
            self.set_integer(*r, v);
        }
    }

    pub fn boolean(&self, r: BooleanRef) -> bool {
        self.booleans[r.0 as usize]
    }
    pub fn set_boolean(&mut self, r: BooleanRef, value: bool) {
        self.booleans[r.0 as usize] = value;
    }
    pub fn booleans<const N: usize>(&self, refs: &[BooleanRef; N]) -> [bool; N] {
        refs.map(|r| self.boolean(r))
    }
    pub fn set_booleans<const N: usize>(&mut self, refs: &[BooleanRef; N], values: &[bool; N]) {
        for (r, &v) in refs.iter().zip(values) {
            self.set_boolean(*r, v);
        }
    }

    /// A String variable's value (strings are validated as UTF-8 when set).
    pub fn string(&self, r: StringRef) -> &str {
        self.strings[r.0 as usize].to_str().unwrap_or_default()
    }
    /// Sets a String variable (allocates: for parameters and rare outputs, not per step).
    /// A value containing NUL is cut at the NUL, as C would see it.
    pub fn set_string(&mut self, r: StringRef, value: &str) {
        let until_nul = value.split('\0').next().unwrap_or_default();
        self.strings[r.0 as usize] = CString::new(until_nul).unwrap_or_default();
    }
    pub(crate) fn set_c_string(&mut self, vr: u32, value: &CStr) {
        self.strings[vr as usize] = value.to_owned();
    }
    pub(crate) fn c_string(&self, vr: u32) -> &CStr {
        &self.strings[vr as usize]
    }
}
