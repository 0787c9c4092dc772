//! Reader of `SystemStructure.ssd` (SSP 1.0), namespace-aware, collecting every problem found.

use super::model::*;
use super::ssv;
use super::xml::*;
use crate::error::Problem;
use crate::units::{Unit, parse_base_unit};
use crate::value::{ScalarType, parse_xs_boolean};
use roxmltree::Node;
use std::collections::{HashMap, HashSet};
use std::path::{Path, PathBuf};

/// The `ssc:Annotation` type of this project's vendor annotation. Its content is one element
/// (any namespace) with a `stepSize` attribute in seconds, e.g.
/// `<ssc:Annotation type="dual-arm-xray.orchestrator"><o:Orchestrator
/// xmlns:o="urn:dual-arm-xray:orchestrator" stepSize="0.001"/></ssc:Annotation>`,
/// placed in the `ssd:DefaultExperiment`'s or the root's `ssd:Annotations`.
pub const ANNOTATION_TYPE: &str = "dual-arm-xray.orchestrator";

const FMU_TYPE: &str = "application/x-fmu-sharedlibrary";

/// The elements SSP 1.0 allows as children of each element this reader visits (from the SSP
/// 1.0 XSDs); anything else is refused with its file, line and name. Foreign content is
/// allowed only inside `ssc:Annotation`.
const ROOT_CHILDREN: &[(&str, &str)] = &[
    (SSD_NS, "System"),
    (SSD_NS, "Enumerations"),
    (SSD_NS, "Units"),
    (SSD_NS, "DefaultExperiment"),
    (SSD_NS, "Annotations"),
];
const SYSTEM_CHILDREN: &[(&str, &str)] = &[
    (SSD_NS, "Connectors"),
    (SSD_NS, "ElementGeometry"),
    (SSD_NS, "ParameterBindings"),
    (SSD_NS, "Elements"),
    (SSD_NS, "Connections"),
    (SSD_NS, "SignalDictionaries"),
    (SSD_NS, "SystemGeometry"),
    (SSD_NS, "GraphicalElements"),
    (SSD_NS, "Annotations"),
];
const COMPONENT_CHILDREN: &[(&str, &str)] = &[
    (SSD_NS, "Connectors"),
    (SSD_NS, "ElementGeometry"),
    (SSD_NS, "ParameterBindings"),
    (SSD_NS, "Annotations"),
];
const CONNECTOR_CHILDREN: &[(&str, &str)] = &[
    (SSC_NS, "Real"),
    (SSC_NS, "Integer"),
    (SSC_NS, "Boolean"),
    (SSC_NS, "String"),
    (SSC_NS, "Enumeration"),
    (SSC_NS, "Binary"),
    (SSD_NS, "ConnectorGeometry"),
    (SSD_NS, "Annotations"),
];
const CONNECTION_CHILDREN: &[(&str, &str)] = &[
    (SSC_NS, "LinearTransformation"),
    (SSC_NS, "BooleanMappingTransformation"),
    (SSC_NS, "IntegerMappingTransformation"),
    (SSC_NS, "EnumerationMappingTransformation"),
    (SSD_NS, "ConnectionGeometry"),
    (SSD_NS, "Annotations"),
];
const BINDING_CHILDREN: &[(&str, &str)] = &[
    (SSD_NS, "ParameterValues"),
    (SSD_NS, "ParameterMapping"),
    (SSD_NS, "Annotations"),
];
const ANNOTATIONS_CHILDREN: &[(&str, &str)] = &[(SSC_NS, "Annotation")];
const SSV_TYPE: &str = "application/x-ssp-parameter-set";

/// Parses an SSD. `base_dir` is the folder relative URIs are resolved against. Returns the
/// structure when no problem was found, every problem otherwise.
pub fn parse_ssd(
    text: &str,
    file: &Path,
    base_dir: &Path,
) -> Result<SystemStructure, Vec<Problem>> {
    let doc = parse_document(text, file).map_err(|p| vec![p])?;
    let mut reader = Reader {
        file,
        base_dir,
        problems: Vec::new(),
    };
    let structure = reader.read_root(doc.root_element());
    if reader.problems.is_empty() {
        structure.ok_or_else(Vec::new)
    } else {
        Err(reader.problems)
    }
}

/// A connection read from the SSD: between two components, or from a system parameter.
enum ReadConnection {
    Components(Connection),
    Parameter(ParameterConnection),
}

struct Reader<'p> {
    file: &'p Path,
    base_dir: &'p Path,
    problems: Vec<Problem>,
}

impl Reader<'_> {
    fn problem(&mut self, node: Node, message: impl Into<String>) {
        self.problems
            .push(Problem::at(location_of(node, self.file), message));
    }

    /// Refuses attributes of `node` other than `allowed` (and id, description).
    fn attrs(&mut self, node: Node, allowed: &[&str]) {
        unexpected_attributes(node, allowed, self.file, &mut self.problems);
    }

    /// Refuses element children of `node` other than `allowed`; checks its `ssd:Annotations`.
    fn only(&mut self, node: Node, allowed: &[(&str, &str)]) {
        unexpected_children(node, allowed, self.file, &mut self.problems);
        for a in children(node, SSD_NS, "Annotations") {
            unexpected_children(a, ANNOTATIONS_CHILDREN, self.file, &mut self.problems);
        }
    }

    fn keep<T>(&mut self, result: Result<T, Problem>) -> Option<T> {
        match result {
            Ok(v) => Some(v),
            Err(p) => {
                self.problems.push(p);
                None
            }
        }
    }

    fn read_root(&mut self, root: Node) -> Option<SystemStructure> {
        if !is(root, SSD_NS, "SystemStructureDescription") {
            self.problem(
                root,
                format!(
                    "root element is <{}> in namespace {:?}; expected <ssd:SystemStructureDescription> in {SSD_NS}",
                    root.tag_name().name(),
                    root.tag_name().namespace().unwrap_or("(none)")
                ),
            );
            return None;
        }
        match root.attribute("version") {
            Some("1.0") => {}
            Some(other) => self.problem(
                root,
                format!("SSP version \"{other}\" is not supported (only 1.0)"),
            ),
            None => self.problem(
                root,
                "<SystemStructureDescription> lacks the required attribute 'version'",
            ),
        }
        self.only(root, ROOT_CHILDREN);
        let name = root.attribute("name").unwrap_or("").to_string();
        let units = child(root, SSD_NS, "Units")
            .map(|u| self.read_units(u))
            .unwrap_or_default();
        let mut default_experiment = DefaultExperiment::default();
        if let Some(de) = child(root, SSD_NS, "DefaultExperiment") {
            self.only(de, &[(SSD_NS, "Annotations")]);
            self.attrs(de, &["startTime", "stopTime"]);
            default_experiment.location = Some(location_of(de, self.file));
            let mut time = |attr: &str| {
                let t = self.keep(double_attr(de, attr, self.file)).flatten();
                match t {
                    Some(x) if !x.is_finite() => {
                        self.problem(
                            de,
                            format!(
                                "<ssd:DefaultExperiment> {attr}=\"{x}\" is not a finite number"
                            ),
                        );
                        None
                    }
                    t => t,
                }
            };
            default_experiment.start_time = time("startTime");
            default_experiment.stop_time = time("stopTime");
            if let (Some(start), Some(stop)) =
                (default_experiment.start_time, default_experiment.stop_time)
                && stop < start
            {
                self.problem(
                    de,
                    format!(
                        "<ssd:DefaultExperiment> stopTime=\"{stop}\" is before startTime=\"{start}\""
                    ),
                );
            }
            self.read_orchestrator_annotation(de, &mut default_experiment);
        }
        self.read_orchestrator_annotation(root, &mut default_experiment);
        let Some(system) = child(root, SSD_NS, "System") else {
            self.problem(root, "no <ssd:System> element");
            return None;
        };
        let system_name = system.attribute("name").unwrap_or("").to_string();
        self.only(system, SYSTEM_CHILDREN);
        let parameters = self.read_system_connectors(system, &system_name);
        let parameter_names: HashSet<&str> = parameters.iter().map(|p| p.name.as_str()).collect();
        let (parameter_values, system_bindings): (Vec<_>, Vec<_>) = self
            .read_bindings(system)
            .into_iter()
            .partition(|b| parameter_names.contains(b.name.as_str()));
        for b in &system_bindings {
            if !b.name.contains('.') {
                self.problems.push(Problem::at(
                    b.location.clone(),
                    format!(
                        "system-level parameter '{}' is neither a parameter connector of system '{system_name}' nor named Component.variable",
                        b.name
                    ),
                ));
            }
        }
        let mut components = Vec::new();
        let mut component_names: HashSet<String> = HashSet::new();
        if let Some(elements) = child(system, SSD_NS, "Elements") {
            for element in elements.children().filter(|c| c.is_element()) {
                if is(element, SSD_NS, "Component") {
                    if let Some(c) = self.read_component(element) {
                        if !component_names.insert(c.name.clone()) {
                            self.problem(
                                element,
                                format!("component name '{}' is used twice", c.name),
                            );
                        }
                        components.push(c);
                    }
                } else if is(element, SSD_NS, "System") {
                    self.problem(
                        element,
                        "nested <ssd:System> elements are not supported: flatten the system",
                    );
                } else {
                    self.problem(
                        element,
                        format!(
                            "element <{}> is not supported in <ssd:Elements>",
                            element.tag_name().name()
                        ),
                    );
                }
            }
        }
        let mut connections = Vec::new();
        let mut parameter_connections = Vec::new();
        if let Some(conns) = child(system, SSD_NS, "Connections") {
            unexpected_children(
                conns,
                &[(SSD_NS, "Connection")],
                self.file,
                &mut self.problems,
            );
            for c in children(conns, SSD_NS, "Connection") {
                match self.read_connection(c, &parameter_names) {
                    Some(ReadConnection::Components(conn)) => connections.push(conn),
                    Some(ReadConnection::Parameter(conn)) => parameter_connections.push(conn),
                    None => {}
                }
            }
        }
        Some(SystemStructure {
            ssd_file: self.file.to_path_buf(),
            name,
            system_name,
            components,
            connections,
            units,
            system_bindings,
            parameters,
            parameter_values,
            parameter_connections,
            default_experiment,
        })
    }

    /// The system's `ssd:Connectors`: parameter connectors only (a value bound once at system
    /// level and connected to components' parameters); signal connectors at the system boundary
    /// would make the system a sub-system, which a flat run does not have.
    fn read_system_connectors(&mut self, system: Node, system_name: &str) -> Vec<SystemParameter> {
        let mut out: Vec<SystemParameter> = Vec::new();
        let Some(connectors) = child(system, SSD_NS, "Connectors") else {
            return out;
        };
        unexpected_children(
            connectors,
            &[(SSD_NS, "Connector")],
            self.file,
            &mut self.problems,
        );
        let owner = format!("system '{system_name}'");
        for c in children(connectors, SSD_NS, "Connector") {
            let Some(conn) = self.read_connector(c, &owner) else {
                continue;
            };
            if conn.kind != ConnectorKind::Parameter {
                self.problem(
                    c,
                    format!(
                        "system '{system_name}', connector '{}': kind \"{}\" at the system boundary is not supported (only parameter: a value bound once and connected to components' parameters; signals connect component to component)",
                        conn.name,
                        conn.kind.as_str()
                    ),
                );
                continue;
            }
            if out.iter().any(|p| p.name == conn.name) {
                self.problem(
                    c,
                    format!(
                        "system '{system_name}': connector '{}' is declared twice",
                        conn.name
                    ),
                );
                continue;
            }
            out.push(SystemParameter {
                name: conn.name,
                ty: conn.ty,
                unit: conn.unit,
                location: conn.location,
            });
        }
        out
    }

    /// Reads our vendor annotation under `parent`'s `ssd:Annotations`: the step size and the
    /// default plots (`<o:Plot name="..." signals="pattern,pattern" title="..." ylabel="..."/>`
    /// children; any other attribute is refused, see [`PLOT_ATTRIBUTES`]).
    fn read_orchestrator_annotation(&mut self, parent: Node, experiment: &mut DefaultExperiment) {
        let Some(annotations) = child(parent, SSD_NS, "Annotations") else {
            return;
        };
        for a in children(annotations, SSC_NS, "Annotation") {
            if a.attribute("type") != Some(ANNOTATION_TYPE) {
                continue;
            }
            for content in a.children().filter(|c| c.is_element()) {
                match self
                    .keep(double_attr(content, "stepSize", self.file))
                    .flatten()
                {
                    Some(h) if h.is_normal() && h > 0.0 && experiment.step_size.is_none() => {
                        experiment.step_size = Some(h);
                        experiment.step_size_location = Some(location_of(content, self.file));
                    }
                    Some(h) if h.is_normal() && h > 0.0 => {}
                    Some(h) => self.problem(
                        content,
                        format!("stepSize=\"{h:e}\" must be a positive, finite and normal number"),
                    ),
                    None => {}
                }
                for plot in content
                    .children()
                    .filter(|c| c.is_element() && c.tag_name().name() == "Plot")
                {
                    unexpected_attributes(plot, PLOT_ATTRIBUTES, self.file, &mut self.problems);
                    match (plot.attribute("name"), plot.attribute("signals")) {
                        (Some(name), Some(signals)) => experiment.plots.push(PlotRequest {
                            name: name.to_string(),
                            patterns: signals.split(',').map(|p| p.trim().to_string()).filter(|p| !p.is_empty()).collect(),
                            title: plot.attribute("title").map(str::to_string),
                            y_label: plot.attribute("ylabel").map(str::to_string),
                        }),
                        _ => self.problem(plot, format!("<Plot> in annotation '{ANNOTATION_TYPE}' needs name and signals attributes")),
                    }
                }
            }
        }
    }

    fn read_units(&mut self, units: Node) -> Vec<Unit> {
        let mut out = Vec::new();
        unexpected_children(units, &[(SSC_NS, "Unit")], self.file, &mut self.problems);
        for u in children(units, SSC_NS, "Unit") {
            unexpected_children(u, &[(SSC_NS, "BaseUnit")], self.file, &mut self.problems);
            let Some(name) = self.keep(required_attr(u, "name", self.file)) else {
                continue;
            };
            match parse_base_unit(name, child(u, SSC_NS, "BaseUnit")) {
                Ok(unit) => out.push(unit),
                Err(message) => self.problem(u, message),
            }
        }
        out
    }

    fn read_component(&mut self, node: Node) -> Option<Component> {
        let name = self
            .keep(required_attr(node, "name", self.file))?
            .to_string();
        let source = self
            .keep(required_attr(node, "source", self.file))?
            .to_string();
        let ty = node.attribute("type").unwrap_or(FMU_TYPE);
        if ty != FMU_TYPE {
            self.problem(
                node,
                format!("component '{name}': type \"{ty}\" is not supported (only {FMU_TYPE})"),
            );
        }
        if let Some(imp) = node.attribute("implementation")
            && imp != "CoSimulation"
            && imp != "any"
        {
            self.problem(node, format!("component '{name}': implementation \"{imp}\" is not supported (only CoSimulation)"));
        }
        let fmu_path = match resolve_uri(&source, self.base_dir) {
            Ok(p) => p,
            Err(message) => {
                self.problem(
                    node,
                    format!("component '{name}': source \"{source}\": {message}"),
                );
                PathBuf::from(&source)
            }
        };
        self.only(node, COMPONENT_CHILDREN);
        self.attrs(node, &["name", "type", "source", "implementation"]);
        let mut connectors = Vec::new();
        let mut connector_names: HashSet<String> = HashSet::new();
        if let Some(cs) = child(node, SSD_NS, "Connectors") {
            unexpected_children(cs, &[(SSD_NS, "Connector")], self.file, &mut self.problems);
            for c in children(cs, SSD_NS, "Connector") {
                if let Some(conn) = self.read_connector(c, &format!("component '{name}'")) {
                    if !connector_names.insert(conn.name.clone()) {
                        self.problem(
                            c,
                            format!(
                                "component '{name}': connector '{}' is declared twice",
                                conn.name
                            ),
                        );
                    }
                    connectors.push(conn);
                }
            }
        }
        let bindings = self.read_bindings(node);
        Some(Component {
            name,
            source,
            fmu_path,
            connectors,
            bindings,
            location: location_of(node, self.file),
        })
    }

    /// `owner` names the connector's element in messages (`component 'main'`, `system 's'`).
    fn read_connector(&mut self, node: Node, owner: &str) -> Option<Connector> {
        let name = self
            .keep(required_attr(node, "name", self.file))?
            .to_string();
        let kind_text = self.keep(required_attr(node, "kind", self.file))?;
        let Some(kind) = ConnectorKind::parse(kind_text) else {
            self.problem(node, format!("{owner}, connector '{name}': kind \"{kind_text}\" is not one of input, output, inout, parameter, calculatedParameter"));
            return None;
        };
        self.only(node, CONNECTOR_CHILDREN);
        self.attrs(node, &["name", "kind"]);
        let mut ty = None;
        let mut unit = None;
        for c in node
            .children()
            .filter(|c| c.is_element() && c.tag_name().namespace() == Some(SSC_NS))
        {
            if let Some(t) = ScalarType::from_element_name(c.tag_name().name()) {
                self.attrs(c, &["unit", "name", "mime-type"]);
                ty = Some(t);
                unit = c.attribute("unit").map(str::to_string);
            } else if c.tag_name().name() == "Binary" {
                self.problem(
                    c,
                    format!("{owner}, connector '{name}': Binary connectors are not supported"),
                );
            }
        }
        Some(Connector {
            name,
            kind,
            ty,
            unit,
            location: location_of(node, self.file),
        })
    }

    fn read_connection(
        &mut self,
        node: Node,
        parameters: &HashSet<&str>,
    ) -> Option<ReadConnection> {
        let start_connector = self
            .keep(required_attr(node, "startConnector", self.file))?
            .to_string();
        let end_connector = self
            .keep(required_attr(node, "endConnector", self.file))?
            .to_string();
        let (start_element, end_element) =
            (node.attribute("startElement"), node.attribute("endElement"));
        let (Some(start_element), Some(end_element)) = (start_element, end_element) else {
            return self.read_parameter_connection(
                node,
                start_element,
                &start_connector,
                end_element,
                &end_connector,
                parameters,
            );
        };
        let suppress_unit_conversion = match node.attribute("suppressUnitConversion") {
            None => false,
            Some(t) => match parse_xs_boolean(t) {
                Some(b) => b,
                None => {
                    self.problem(
                        node,
                        format!("suppressUnitConversion=\"{t}\" is not a boolean"),
                    );
                    false
                }
            },
        };
        self.only(node, CONNECTION_CHILDREN);
        self.attrs(
            node,
            &[
                "startElement",
                "startConnector",
                "endElement",
                "endConnector",
                "suppressUnitConversion",
            ],
        );
        let mut transformation = None;
        for t in node
            .children()
            .filter(|c| c.is_element() && c.tag_name().namespace() == Some(SSC_NS))
        {
            match t.tag_name().name() {
                // Refused by `only` above.
                name if !CONNECTION_CHILDREN.contains(&(SSC_NS, name)) => {}
                "LinearTransformation" => {
                    self.attrs(t, &["factor", "offset"]);
                    let factor = self.keep(double_attr(t, "factor", self.file)).flatten().unwrap_or(1.0);
                    let offset = self.keep(double_attr(t, "offset", self.file)).flatten().unwrap_or(0.0);
                    transformation = Some(LinearTransformation { factor, offset });
                }
                other => self.problem(t, format!("connection {start_element}.{start_connector} -> {end_element}.{end_connector}: transformation <{other}> is not supported (only LinearTransformation)")),
            }
        }
        Some(ReadConnection::Components(Connection {
            start_element: start_element.to_string(),
            start_connector,
            end_element: end_element.to_string(),
            end_connector,
            transformation,
            suppress_unit_conversion,
            location: location_of(node, self.file),
        }))
    }

    /// A connection with the system at one end: only from a system parameter connector (no
    /// `startElement`) to a component's connector, with no transformation.
    fn read_parameter_connection(
        &mut self,
        node: Node,
        start_element: Option<&str>,
        start_connector: &str,
        end_element: Option<&str>,
        end_connector: &str,
        parameters: &HashSet<&str>,
    ) -> Option<ReadConnection> {
        let from = start_element.map_or(start_connector.to_string(), |e| {
            format!("{e}.{start_connector}")
        });
        let to = end_element.map_or(end_connector.to_string(), |e| {
            format!("{e}.{end_connector}")
        });
        let label = format!("connection {from} -> {to}");
        let (None, Some(end_element)) = (start_element, end_element) else {
            self.problem(node, format!("{label} ends at the system boundary: only connections from a system parameter connector to a component are supported (flat systems)"));
            return None;
        };
        if !parameters.contains(start_connector) {
            self.problem(node, format!("{label} starts at the system boundary, but the system has no parameter connector '{start_connector}': declare it in the system's <ssd:Connectors> with kind=\"parameter\""));
            return None;
        }
        self.attrs(node, &["startConnector", "endElement", "endConnector"]);
        self.only(
            node,
            &[(SSD_NS, "ConnectionGeometry"), (SSD_NS, "Annotations")],
        );
        Some(ReadConnection::Parameter(ParameterConnection {
            parameter: start_connector.to_string(),
            end_element: end_element.to_string(),
            end_connector: end_connector.to_string(),
            location: location_of(node, self.file),
        }))
    }

    /// Reads `ssd:ParameterBindings` of a component or system: inline `ssv:ParameterSet`s and
    /// referenced `.ssv` files, with the binding's `prefix` prepended to every name.
    fn read_bindings(&mut self, owner: Node) -> Vec<ParameterValue> {
        let mut out = Vec::new();
        let Some(bindings) = child(owner, SSD_NS, "ParameterBindings") else {
            return out;
        };
        unexpected_children(
            bindings,
            &[(SSD_NS, "ParameterBinding")],
            self.file,
            &mut self.problems,
        );
        // Name → (value, where) of every binding of this owner, for conflicting duplicates.
        let mut seen: HashMap<String, (crate::value::Value, crate::error::Location)> =
            HashMap::new();
        for b in children(bindings, SSD_NS, "ParameterBinding") {
            self.only(b, BINDING_CHILDREN);
            self.attrs(b, &["type", "source", "sourceBase", "prefix"]);
            if let Some(base) = b.attribute("sourceBase")
                && base != "SSD"
            {
                self.problem(
                    b,
                    format!("sourceBase=\"{base}\" is not supported (only SSD: sources relative to the SSD)"),
                );
            }
            let ty = b.attribute("type").unwrap_or(SSV_TYPE);
            if ty != SSV_TYPE {
                self.problem(
                    b,
                    format!("parameter binding type \"{ty}\" is not supported (only {SSV_TYPE})"),
                );
                continue;
            }
            if child(b, SSD_NS, "ParameterMapping").is_some() {
                self.problem(
                    b,
                    "ssd:ParameterMapping is not supported: name the variables directly",
                );
            }
            let prefix = b.attribute("prefix").unwrap_or("");
            let mut values = Vec::new();
            if let Some(source) = b.attribute("source") {
                match resolve_uri(source, self.base_dir) {
                    Ok(path) => match ssv::read_ssv_file(&path) {
                        Ok(v) => values.extend(v),
                        Err(problems) => self.problems.extend(problems),
                    },
                    Err(message) => self.problem(
                        b,
                        format!("parameter binding source \"{source}\": {message}"),
                    ),
                }
            }
            if let Some(pv) = child(b, SSD_NS, "ParameterValues") {
                unexpected_children(
                    pv,
                    &[(SSV_NS, "ParameterSet")],
                    self.file,
                    &mut self.problems,
                );
                for set in children(pv, SSV_NS, "ParameterSet") {
                    match ssv::read_parameter_set(set, self.file) {
                        Ok(v) => values.extend(v),
                        Err(problems) => self.problems.extend(problems),
                    }
                }
            }
            for mut v in values {
                v.name = format!("{prefix}{}", v.name);
                match seen.get(&v.name) {
                    Some((value, first)) if *value != v.value => {
                        self.problems.push(Problem::at(
                            v.location.clone(),
                            format!(
                                "parameter '{}' = {} conflicts with {} set at {first}",
                                v.name, v.value, value
                            ),
                        ));
                        continue;
                    }
                    Some(_) => continue, // the same value again: applied once
                    None => {
                        seen.insert(v.name.clone(), (v.value.clone(), v.location.clone()));
                    }
                }
                out.push(v);
            }
        }
        out
    }
}

/// Resolves an SSP `source` URI (relative reference, `file:/…`, `file:///…`, percent-encoded) to a
/// path. Other schemes are refused.
pub fn resolve_uri(uri: &str, base_dir: &Path) -> Result<PathBuf, String> {
    let decoded = percent_decode(uri)?;
    if let Some(rest) = decoded.strip_prefix("file:") {
        // file:///abs, file:/abs, file://localhost/abs
        let path = rest
            .strip_prefix("//localhost")
            .or_else(|| rest.strip_prefix("//"))
            .unwrap_or(rest);
        if !path.starts_with('/') {
            return Err("a file: URI must hold an absolute path".into());
        }
        return Ok(PathBuf::from(path));
    }
    if let Some(colon) = decoded.find(':')
        && decoded[..colon]
            .chars()
            .all(|c| c.is_ascii_alphanumeric() || "+-.".contains(c))
        && colon > 1
    {
        return Err(format!(
            "URI scheme '{}' is not supported",
            &decoded[..colon]
        ));
    }
    Ok(base_dir.join(decoded))
}

fn percent_decode(text: &str) -> Result<String, String> {
    let bytes = text.as_bytes();
    let mut out = Vec::with_capacity(bytes.len());
    let mut i = 0;
    while i < bytes.len() {
        if bytes[i] == b'%' {
            let hex = text.get(i + 1..i + 3).ok_or("truncated percent escape")?;
            out.push(
                u8::from_str_radix(hex, 16).map_err(|_| format!("bad percent escape %{hex}"))?,
            );
            i += 3;
        } else {
            out.push(bytes[i]);
            i += 1;
        }
    }
    String::from_utf8(out).map_err(|_| "percent escapes do not decode to UTF-8".into())
}

#[cfg(test)]
mod tests {
    use super::*;

    const HEAD: &str = r#"<?xml version="1.0"?>
<ssd:SystemStructureDescription xmlns:ssd="http://ssp-standard.org/SSP1/SystemStructureDescription"
  xmlns:ssc="http://ssp-standard.org/SSP1/SystemStructureCommon"
  xmlns:ssv="http://ssp-standard.org/SSP1/SystemStructureParameterValues" version="1.0" name="t">
"#;

    fn parse(body: &str) -> Result<SystemStructure, Vec<Problem>> {
        parse_ssd(
            &format!("{HEAD}{body}</ssd:SystemStructureDescription>"),
            Path::new("t.ssd"),
            Path::new("dir"),
        )
    }

    #[test]
    fn reads_components_connections_bindings_and_annotation() {
        let s = parse(
            r#"<ssd:System name="s">
  <ssd:ParameterBindings><ssd:ParameterBinding><ssd:ParameterValues><ssv:ParameterSet version="1.0" name="p"><ssv:Parameters>
    <ssv:Parameter name="a.k"><ssv:Integer value="3"/></ssv:Parameter></ssv:Parameters></ssv:ParameterSet></ssd:ParameterValues></ssd:ParameterBinding></ssd:ParameterBindings>
  <ssd:Elements>
    <ssd:Component name="a" source="fmus/A%20B.fmu">
      <ssd:Connectors><ssd:Connector name="y" kind="output"><ssc:Real unit="mm"/></ssd:Connector></ssd:Connectors>
      <ssd:ParameterBindings><ssd:ParameterBinding prefix="p_"><ssd:ParameterValues><ssv:ParameterSet version="1.0" name="q"><ssv:Parameters>
        <ssv:Parameter name="on"><ssv:Boolean value="true"/></ssv:Parameter>
        <ssv:Parameter name="robot"><ssv:String value="panda"/></ssv:Parameter></ssv:Parameters></ssv:ParameterSet></ssd:ParameterValues></ssd:ParameterBinding></ssd:ParameterBindings>
    </ssd:Component>
    <ssd:Component name="b" source="file:///opt/b.fmu"/>
  </ssd:Elements>
  <ssd:Connections><ssd:Connection startElement="a" startConnector="y" endElement="b" endConnector="u"><ssc:LinearTransformation factor="2" offset="-1"/></ssd:Connection></ssd:Connections>
</ssd:System>
<ssd:Units><ssc:Unit name="mm"><ssc:BaseUnit m="1" factor="0.001"/></ssc:Unit></ssd:Units>
<ssd:DefaultExperiment startTime="0.5" stopTime="2"><ssd:Annotations><ssc:Annotation type="dual-arm-xray.orchestrator">
  <o:Orchestrator xmlns:o="urn:x" stepSize="0.002"><o:Plot name="p" signals="a.y, b.*"/></o:Orchestrator></ssc:Annotation></ssd:Annotations></ssd:DefaultExperiment>
"#,
        )
        .unwrap();
        assert_eq!(s.components[0].fmu_path, Path::new("dir/fmus/A B.fmu"));
        assert_eq!(s.components[1].fmu_path, Path::new("/opt/b.fmu"));
        assert_eq!(s.components[0].connectors[0].unit.as_deref(), Some("mm"));
        assert_eq!(s.components[0].bindings[0].name, "p_on");
        assert_eq!(
            s.components[0].bindings[1].value,
            crate::value::Value::String("panda".into())
        );
        assert_eq!(s.system_bindings[0].name, "a.k");
        assert_eq!(
            s.connections[0].transformation,
            Some(LinearTransformation {
                factor: 2.0,
                offset: -1.0
            })
        );
        assert_eq!(s.units[0].factor, 0.001);
        let de = &s.default_experiment;
        assert_eq!(
            (de.start_time, de.stop_time, de.step_size),
            (Some(0.5), Some(2.0), Some(0.002))
        );
        assert_eq!(
            de.plots[0].patterns,
            vec!["a.y".to_string(), "b.*".to_string()]
        );
    }

    #[test]
    fn problems_name_file_line_component_and_connector() {
        let err = parse(
            r#"<ssd:System name="s"><ssd:Elements>
<ssd:Component name="a" source="a.fmu">
  <ssd:Connectors><ssd:Connector name="y" kind="sideways"/></ssd:Connectors>
</ssd:Component>
<ssd:Component name="a" source="http://example.com/a.fmu"/>
</ssd:Elements>
<ssd:Connections><ssd:Connection startConnector="y" endElement="a" endConnector="u"/></ssd:Connections>
</ssd:System>
"#,
        )
        .unwrap_err();
        let text: Vec<String> = err.iter().map(|p| p.to_string()).collect();
        let all = text.join("\n");
        assert!(
            all.contains("t.ssd:7: component 'a', connector 'y': kind \"sideways\""),
            "{all}"
        );
        assert!(
            all.contains(
                "t.ssd:9: component 'a': source \"http://example.com/a.fmu\": URI scheme 'http'"
            ),
            "{all}"
        );
        assert!(
            all.contains("t.ssd:9: component name 'a' is used twice"),
            "{all}"
        );
        assert!(
            all.contains("t.ssd:11: connection y -> a.u starts at the system boundary, but the system has no parameter connector 'y'"),
            "{all}"
        );
    }

    #[test]
    fn system_parameter_connectors_are_read_with_their_values_and_connections() {
        let s = parse(
            r#"<ssd:System name="s">
<ssd:Connectors>
  <ssd:Connector name="base_x" kind="parameter"><ssc:Real unit="m"/></ssd:Connector>
</ssd:Connectors>
<ssd:ParameterBindings><ssd:ParameterBinding><ssd:ParameterValues><ssv:ParameterSet version="1.0" name="p"><ssv:Parameters>
  <ssv:Parameter name="base_x"><ssv:Real value="0.25"/></ssv:Parameter>
  <ssv:Parameter name="a.k"><ssv:Real value="2"/></ssv:Parameter>
</ssv:Parameters></ssv:ParameterSet></ssd:ParameterValues></ssd:ParameterBinding></ssd:ParameterBindings>
<ssd:Elements><ssd:Component name="a" source="a.fmu"/></ssd:Elements>
<ssd:Connections><ssd:Connection startConnector="base_x" endElement="a" endConnector="x"/></ssd:Connections>
</ssd:System>
"#,
        )
        .unwrap();
        assert_eq!(s.parameters.len(), 1);
        assert_eq!(s.parameters[0].name, "base_x");
        assert_eq!(s.parameters[0].unit.as_deref(), Some("m"));
        assert_eq!(s.parameter_values.len(), 1);
        assert_eq!(s.parameter_values[0].value, crate::value::Value::Real(0.25));
        assert_eq!(
            s.system_bindings.len(),
            1,
            "a.k stays a component's binding"
        );
        assert_eq!(s.parameter_connections.len(), 1);
        let c = &s.parameter_connections[0];
        assert_eq!(
            (
                c.parameter.as_str(),
                c.end_element.as_str(),
                c.end_connector.as_str()
            ),
            ("base_x", "a", "x")
        );
        assert!(s.connections.is_empty());
    }

    #[test]
    fn system_boundary_signals_and_unknown_system_names_are_refused() {
        let err = parse(
            r#"<ssd:System name="s">
<ssd:Connectors>
  <ssd:Connector name="u" kind="input"><ssc:Real/></ssd:Connector>
</ssd:Connectors>
<ssd:ParameterBindings><ssd:ParameterBinding><ssd:ParameterValues><ssv:ParameterSet version="1.0" name="p"><ssv:Parameters>
  <ssv:Parameter name="nodot"><ssv:Real value="1"/></ssv:Parameter>
</ssv:Parameters></ssv:ParameterSet></ssd:ParameterValues></ssd:ParameterBinding></ssd:ParameterBindings>
<ssd:Elements><ssd:Component name="a" source="a.fmu"/></ssd:Elements>
<ssd:Connections><ssd:Connection startElement="a" startConnector="y" endConnector="u"/></ssd:Connections>
</ssd:System>
"#,
        )
        .unwrap_err();
        let all: Vec<String> = err.iter().map(|p| p.to_string()).collect();
        let all = all.join("\n");
        for needle in [
            "t.ssd:7: system 's', connector 'u': kind \"input\" at the system boundary is not supported",
            "t.ssd:10: system-level parameter 'nodot' is neither a parameter connector of system 's' nor named Component.variable",
            "t.ssd:13: connection a.y -> u ends at the system boundary",
        ] {
            assert!(all.contains(needle), "'{needle}' missing in:\n{all}");
        }
    }

    #[test]
    fn wrong_namespace_is_refused() {
        let err = parse_ssd(
            "<SystemStructureDescription version=\"1.0\"/>",
            Path::new("t.ssd"),
            Path::new("."),
        )
        .unwrap_err();
        assert!(
            err[0]
                .to_string()
                .contains("expected <ssd:SystemStructureDescription>"),
            "{}",
            err[0]
        );
    }
}
