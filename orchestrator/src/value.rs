//! Scalar types and values shared by SSP connectors, parameter bindings and FMI variables.

use std::fmt;

/// The type of a scalar (SSP `ssc:Real` … or an FMI 2.0 `ScalarVariable` type child).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum ScalarType {
    Real,
    Integer,
    Boolean,
    String,
    Enumeration,
}

impl ScalarType {
    /// Parses the XML element name of a type child (`Real`, `Integer`, …).
    pub fn from_element_name(name: &str) -> Option<Self> {
        Some(match name {
            "Real" => ScalarType::Real,
            "Integer" => ScalarType::Integer,
            "Boolean" => ScalarType::Boolean,
            "String" => ScalarType::String,
            "Enumeration" => ScalarType::Enumeration,
            _ => return None,
        })
    }
}

impl fmt::Display for ScalarType {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            ScalarType::Real => "Real",
            ScalarType::Integer => "Integer",
            ScalarType::Boolean => "Boolean",
            ScalarType::String => "String",
            ScalarType::Enumeration => "Enumeration",
        })
    }
}

/// A typed value of a parameter binding or a start value.
#[derive(Debug, Clone, PartialEq)]
pub enum Value {
    Real(f64),
    /// Integer and Enumeration values (FMI 2.0 sets both as fmi2Integer).
    Integer(i32),
    Boolean(bool),
    String(String),
}

impl Value {
    pub fn scalar_type(&self) -> ScalarType {
        match self {
            Value::Real(_) => ScalarType::Real,
            Value::Integer(_) => ScalarType::Integer,
            Value::Boolean(_) => ScalarType::Boolean,
            Value::String(_) => ScalarType::String,
        }
    }

    /// Whether this value may be assigned to a variable of `ty`.
    pub fn fits(&self, ty: ScalarType) -> bool {
        matches!(
            (self, ty),
            (Value::Real(_), ScalarType::Real)
                | (
                    Value::Integer(_),
                    ScalarType::Integer | ScalarType::Enumeration
                )
                | (Value::Boolean(_), ScalarType::Boolean)
                | (Value::String(_), ScalarType::String)
        )
    }
}

impl fmt::Display for Value {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Value::Real(v) => write!(f, "{v}"),
            Value::Integer(v) => write!(f, "{v}"),
            Value::Boolean(v) => write!(f, "{v}"),
            Value::String(v) => write!(f, "\"{v}\""),
        }
    }
}

/// Parses an xs:boolean (`true`, `false`, `1`, `0`).
pub fn parse_xs_boolean(text: &str) -> Option<bool> {
    match text.trim() {
        "true" | "1" => Some(true),
        "false" | "0" => Some(false),
        _ => None,
    }
}

/// Parses an xs:double, including `INF`, `-INF` and `NaN`.
pub fn parse_xs_double(text: &str) -> Option<f64> {
    match text.trim() {
        "INF" => Some(f64::INFINITY),
        "-INF" => Some(f64::NEG_INFINITY),
        "NaN" => Some(f64::NAN),
        other => other.parse().ok(),
    }
}
