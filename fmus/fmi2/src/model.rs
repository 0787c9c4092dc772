//! Static description of a model: what the code generator emits from modelDescription.xml.

/// Value reference of a Real variable (typed so that a Real cannot be read as an Integer).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct RealRef(pub u32);
/// Value reference of an Integer (or Enumeration) variable.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct IntegerRef(pub u32);
/// Value reference of a Boolean variable.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct BooleanRef(pub u32);
/// Value reference of a String variable.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct StringRef(pub u32);

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum VarType {
    Real,
    /// Integer and Enumeration (both are `fmi2Integer` on the C side).
    Integer,
    Boolean,
    String,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Causality {
    Parameter,
    CalculatedParameter,
    Input,
    Output,
    Local,
    Independent,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Variability {
    Constant,
    Fixed,
    Tunable,
    Discrete,
    Continuous,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Initial {
    Exact,
    Approx,
    Calculated,
    /// No `initial` applies (inputs, independent).
    None,
}

/// Start value from the XML (`None` where the XML gives none: calculated variables).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Start {
    None,
    Real(f64),
    Integer(i32),
    Boolean(bool),
    String(&'static str),
}

/// One `<ScalarVariable>`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct VarDef {
    pub name: &'static str,
    pub value_reference: u32,
    pub var_type: VarType,
    pub causality: Causality,
    pub variability: Variability,
    /// Effective `initial` (the XML's, or the standard's default for the combination).
    pub initial: Initial,
    pub start: Start,
}

impl VarDef {
    /// May fmi2Set* write this variable before/while initialising (FMI 2.0 §4.2.4 table)?
    pub fn settable_before_init(&self) -> bool {
        self.variability != Variability::Constant
            && (self.causality == Causality::Input
                || matches!(self.initial, Initial::Exact | Initial::Approx))
            && self.causality != Causality::Independent
    }

    /// May fmi2Set* write this variable in step mode (inputs and tunable parameters only)?
    pub fn settable_after_init(&self) -> bool {
        self.causality == Causality::Input
            || (self.causality == Causality::Parameter && self.variability == Variability::Tunable)
    }
}

/// Everything the layer needs to know about a model, generated from its modelDescription.xml.
#[derive(Debug)]
pub struct ModelInfo {
    pub model_identifier: &'static str,
    pub model_name: &'static str,
    pub guid: &'static str,
    /// Names of `<LogCategories>`; fmi2SetDebugLogging refuses any other.
    pub log_categories: &'static [&'static str],
    pub variables: &'static [VarDef],
}
