//! The system structure as read from an SSD (SSP 1.0), before it is matched against the FMUs.

use crate::error::Location;
use crate::units::Unit;
use crate::value::{ScalarType, Value};
use std::path::PathBuf;

/// A whole `SystemStructureDescription` with one flat system.
#[derive(Debug, Clone)]
pub struct SystemStructure {
    /// The SSD file (for messages).
    pub ssd_file: PathBuf,
    pub name: String,
    pub system_name: String,
    pub components: Vec<Component>,
    pub connections: Vec<Connection>,
    /// `ssd:Units` of the SSD.
    pub units: Vec<Unit>,
    /// System-level bindings of components' variables; names are `Component.variable`.
    pub system_bindings: Vec<ParameterValue>,
    /// The system's own parameter connectors (`<ssd:System><ssd:Connectors>`, kind
    /// `parameter`): a value set once, reaching every component parameter connected to it.
    pub parameters: Vec<SystemParameter>,
    /// The system-level bindings that name a system parameter (no component prefix).
    pub parameter_values: Vec<ParameterValue>,
    /// Connections from a system parameter to a component's parameter.
    pub parameter_connections: Vec<ParameterConnection>,
    pub default_experiment: DefaultExperiment,
}

#[derive(Debug, Clone, Default, PartialEq)]
pub struct DefaultExperiment {
    /// Start time (s).
    pub start_time: Option<f64>,
    /// Stop time (s).
    pub stop_time: Option<f64>,
    /// Communication step size (s) from our vendor annotation, see [`crate::ssp::ANNOTATION_TYPE`].
    pub step_size: Option<f64>,
    /// Plots requested by the vendor annotation (`<Plot name=".." signals=".."/>`).
    pub plots: Vec<PlotRequest>,
    /// Where the `ssd:DefaultExperiment` element is (for messages about its times).
    pub location: Option<Location>,
    /// Where the annotation element giving `step_size` is.
    pub step_size_location: Option<Location>,
}

/// The attributes an annotation's `<Plot>` may have (a misspelled one is refused with its line).
pub const PLOT_ATTRIBUTES: &[&str] = &["name", "signals", "title", "ylabel"];

/// A plot named `name` of the signals matching `patterns`.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct PlotRequest {
    pub name: String,
    pub patterns: Vec<String>,
    /// The `title` attribute: the title in words.
    pub title: Option<String>,
    /// The `ylabel` attribute: what the vertical axis shows (its unit comes from the signals).
    pub y_label: Option<String>,
}

#[derive(Debug, Clone)]
pub struct Component {
    pub name: String,
    /// The `source` attribute as written.
    pub source: String,
    /// The FMU file it resolves to.
    pub fmu_path: PathBuf,
    pub connectors: Vec<Connector>,
    /// Component-level bindings; names are the FMU's variable names.
    pub bindings: Vec<ParameterValue>,
    pub location: Location,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ConnectorKind {
    Input,
    Output,
    InOut,
    Parameter,
    CalculatedParameter,
}

impl ConnectorKind {
    pub fn parse(text: &str) -> Option<Self> {
        Some(match text {
            "input" => ConnectorKind::Input,
            "output" => ConnectorKind::Output,
            "inout" => ConnectorKind::InOut,
            "parameter" => ConnectorKind::Parameter,
            "calculatedParameter" => ConnectorKind::CalculatedParameter,
            _ => return None,
        })
    }
    pub fn as_str(self) -> &'static str {
        match self {
            ConnectorKind::Input => "input",
            ConnectorKind::Output => "output",
            ConnectorKind::InOut => "inout",
            ConnectorKind::Parameter => "parameter",
            ConnectorKind::CalculatedParameter => "calculatedParameter",
        }
    }
}

#[derive(Debug, Clone)]
pub struct Connector {
    pub name: String,
    pub kind: ConnectorKind,
    /// The type child (`ssc:Real` …); SSP 1.0 makes it optional.
    pub ty: Option<ScalarType>,
    /// `unit` attribute of an `ssc:Real` type child.
    pub unit: Option<String>,
    pub location: Location,
}

/// A parameter connector of the system itself: one value (bound at system level) given to every
/// component parameter a connection joins to it.
#[derive(Debug, Clone)]
pub struct SystemParameter {
    pub name: String,
    /// The type child (`ssc:Real` …); optional in SSP 1.0 (then the connected variables decide).
    pub ty: Option<ScalarType>,
    pub unit: Option<String>,
    pub location: Location,
}

/// `<ssd:Connection startConnector="p" endElement="c" endConnector="v"/>` with no
/// `startElement`: system parameter `p` gives its value to parameter `v` of component `c`.
#[derive(Debug, Clone)]
pub struct ParameterConnection {
    pub parameter: String,
    pub end_element: String,
    pub end_connector: String,
    pub location: Location,
}

/// `ssc:LinearTransformation`: `target = factor * source + offset`, applied after unit conversion.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LinearTransformation {
    pub factor: f64,
    pub offset: f64,
}

#[derive(Debug, Clone)]
pub struct Connection {
    pub start_element: String,
    pub start_connector: String,
    pub end_element: String,
    pub end_connector: String,
    pub transformation: Option<LinearTransformation>,
    pub suppress_unit_conversion: bool,
    pub location: Location,
}

/// One parameter value from an inline `ssv:ParameterSet` or an `.ssv` file.
#[derive(Debug, Clone)]
pub struct ParameterValue {
    pub name: String,
    pub value: Value,
    pub location: Location,
}
