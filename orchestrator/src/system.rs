//! Matching an SSD against its FMUs' modelDescriptions: every connector, connection and binding
//! is resolved to FMU variables, with types, causalities and units checked. All problems found
//! are reported together.

use crate::error::{Location, Problem};
use crate::fmu::{Causality, ModelDescription, ScalarVariable, Variability};
use crate::ssp::{Component, ConnectorKind, SystemStructure};
use crate::units::{Affine, Unit, conversion};
use crate::value::{ScalarType, Value};
use std::collections::HashMap;
use std::path::PathBuf;

/// A variable of a component: indices into [`ResolvedSystem::components`] and the FMU's
/// [`ModelDescription::variables`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct Port {
    pub component: usize,
    pub variable: usize,
}

#[derive(Debug, Clone)]
pub struct ResolvedComponent {
    pub name: String,
    /// Index into [`ResolvedSystem::fmus`].
    pub fmu: usize,
}

#[derive(Debug, Clone)]
pub struct ResolvedConnection {
    pub from: Port,
    pub to: Port,
    pub ty: ScalarType,
    /// Unit conversion followed by the LinearTransformation (Real only).
    pub map: Affine,
    /// The end is a parameter: the connection is applied in initialization mode only (a
    /// fixed parameter cannot change after fmi2ExitInitializationMode), e.g. the IK's initial
    /// solution as the plant's initial joint positions.
    pub init_only: bool,
    pub location: Location,
}

#[derive(Debug, Clone)]
pub struct ResolvedBinding {
    pub port: Port,
    pub value: Value,
    pub location: Location,
}

#[derive(Debug, Clone)]
pub struct FmuModel {
    pub path: PathBuf,
    pub model_description: ModelDescription,
}

#[derive(Debug, Clone)]
pub struct ResolvedSystem {
    pub structure: SystemStructure,
    pub fmus: Vec<FmuModel>,
    pub components: Vec<ResolvedComponent>,
    pub connections: Vec<ResolvedConnection>,
    pub bindings: Vec<ResolvedBinding>,
}

impl ResolvedSystem {
    pub fn model_description(&self, component: usize) -> &ModelDescription {
        &self.fmus[self.components[component].fmu].model_description
    }
    pub fn variable(&self, port: Port) -> &ScalarVariable {
        &self.model_description(port.component).variables[port.variable]
    }
    /// `component.variable`
    pub fn port_name(&self, port: Port) -> String {
        format!(
            "{}.{}",
            self.components[port.component].name,
            self.variable(port).name
        )
    }
    pub fn component_index(&self, name: &str) -> Option<usize> {
        self.components.iter().position(|c| c.name == name)
    }
    /// Whether output `output` of a component depends directly on its input `input` (both
    /// variable indices), per ModelStructure; an output without a listed dependency set depends
    /// on all inputs.
    pub fn depends_on(&self, component: usize, output: usize, input: usize) -> bool {
        match self
            .model_description(component)
            .output_dependencies(output)
        {
            Some(deps) => match &deps.dependencies {
                Some(list) => list.contains(&input),
                None => true,
            },
            None => true,
        }
    }
}

/// The distinct FMU files the components use, in first-use order.
pub fn fmu_paths(structure: &SystemStructure) -> Vec<PathBuf> {
    let mut paths: Vec<PathBuf> = Vec::new();
    for c in &structure.components {
        if !paths.contains(&c.fmu_path) {
            paths.push(c.fmu_path.clone());
        }
    }
    paths
}

/// Resolves `structure` against the modelDescriptions of [`fmu_paths`] (same order; `None` for an
/// FMU that could not be read, whose problems the caller has already reported).
pub fn resolve(
    structure: SystemStructure,
    models: Vec<Option<ModelDescription>>,
) -> Result<ResolvedSystem, Vec<Problem>> {
    let paths = fmu_paths(&structure);
    assert_eq!(paths.len(), models.len(), "one model per FMU path");
    let mut problems = Vec::new();
    let unreadable: Vec<bool> = models.iter().map(Option::is_none).collect();
    let fmus: Vec<FmuModel> = paths
        .iter()
        .zip(models)
        .map(|(path, md)| FmuModel {
            path: path.clone(),
            model_description: md.unwrap_or_else(|| empty_model(path)),
        })
        .collect();
    let components: Vec<ResolvedComponent> = structure
        .components
        .iter()
        .map(|c| ResolvedComponent {
            name: c.name.clone(),
            fmu: paths
                .iter()
                .position(|p| *p == c.fmu_path)
                .expect("path listed"),
        })
        .collect();
    let usable = |ci: usize| !unreadable[components[ci].fmu];

    for (fi, fmu) in fmus.iter().enumerate() {
        let users: Vec<&str> = components
            .iter()
            .filter(|c| c.fmu == fi)
            .map(|c| c.name.as_str())
            .collect();
        let once = fmu
            .model_description
            .co_simulation
            .as_ref()
            .is_some_and(|cs| cs.only_one_instance);
        if once && users.len() > 1 {
            problems.push(Problem::new(
                Some(Location::file(&structure.ssd_file)),
                format!(
                    "components {} share FMU {}, which declares canBeInstantiatedOnlyOncePerProcess=\"true\"",
                    users.join(", "),
                    fmu.path.display()
                ),
            ));
        }
    }
    for (ci, c) in structure.components.iter().enumerate() {
        if usable(ci) {
            check_connectors(
                c,
                &fmus[components[ci].fmu].model_description,
                &mut problems,
            );
        }
    }

    // Name lookups by hash: a system with many connectors and connections stays linear.
    let component_of: HashMap<&str, usize> = structure
        .components
        .iter()
        .enumerate()
        .rev()
        .map(|(i, c)| (c.name.as_str(), i))
        .collect();
    let connector_names: Vec<std::collections::HashSet<&str>> = structure
        .components
        .iter()
        .map(|c| c.connectors.iter().map(|k| k.name.as_str()).collect())
        .collect();
    let mut connections = Vec::new();
    let mut driven: HashMap<Port, Location> = HashMap::new();
    for conn in &structure.connections {
        let label = format!(
            "connection {}.{} -> {}.{}",
            conn.start_element, conn.start_connector, conn.end_element, conn.end_connector
        );
        let mut end = |element: &str, connector: &str, role: &str| -> Option<(usize, usize)> {
            let Some(&ci) = component_of.get(element) else {
                problems.push(Problem::at(
                    conn.location.clone(),
                    format!("{label}: unknown component '{element}'"),
                ));
                return None;
            };
            if !usable(ci) {
                return None;
            }
            if !connector_names[ci].contains(connector) {
                problems.push(Problem::at(
                    conn.location.clone(),
                    format!("{label}: component '{element}' has no connector '{connector}' ({role}); declare it in its <ssd:Connectors>"),
                ));
                return None;
            }
            let md = &fmus[components[ci].fmu].model_description;
            let (vi, _) = md.variable(connector)?; // a missing variable is reported by check_connectors
            Some((ci, vi))
        };
        let from = end(&conn.start_element, &conn.start_connector, "start");
        let to = end(&conn.end_element, &conn.end_connector, "end");
        let (Some((fc, fv)), Some((tc, tv))) = (from, to) else {
            continue;
        };
        let from = Port {
            component: fc,
            variable: fv,
        };
        let to = Port {
            component: tc,
            variable: tv,
        };
        let fmd = &fmus[components[fc].fmu].model_description;
        let tmd = &fmus[components[tc].fmu].model_description;
        let (fvar, tvar) = (&fmd.variables[fv], &tmd.variables[tv]);
        let mut ok = true;
        if fvar.causality != Causality::Output {
            problems.push(Problem::at(
                conn.location.clone(),
                format!(
                    "{label}: start '{}.{}' has causality {}, expected output",
                    conn.start_element,
                    fvar.name,
                    fvar.causality.as_str()
                ),
            ));
            ok = false;
        }
        let init_only = tvar.causality == Causality::Parameter;
        if init_only && tvar.variability == Variability::Constant {
            problems.push(Problem::at(
                conn.location.clone(),
                format!(
                    "{label}: end '{}.{}' is a constant parameter and cannot be set",
                    conn.end_element, tvar.name
                ),
            ));
            ok = false;
        } else if tvar.causality != Causality::Input && !init_only {
            problems.push(Problem::at(
                conn.location.clone(),
                format!(
                    "{label}: end '{}.{}' has causality {}, expected input (or parameter, set in initialization mode)",
                    conn.end_element,
                    tvar.name,
                    tvar.causality.as_str()
                ),
            ));
            ok = false;
        }
        let ty = fvar.ty;
        if normalize(fvar.ty) != normalize(tvar.ty) {
            problems.push(Problem::at(
                conn.location.clone(),
                format!(
                    "{label}: type mismatch: {} is {} but {} is {}",
                    fvar.name, fvar.ty, tvar.name, tvar.ty
                ),
            ));
            ok = false;
        } else if ty == ScalarType::String {
            problems.push(Problem::at(
                conn.location.clone(),
                format!("{label}: String connections are not supported"),
            ));
            ok = false;
        }
        let mut map = Affine::IDENTITY;
        if ok && ty == ScalarType::Real {
            let from_unit =
                connector_unit(&structure.components[fc], &fvar.name).or(fvar.unit.clone());
            let to_unit =
                connector_unit(&structure.components[tc], &tvar.name).or(tvar.unit.clone());
            if let (Some(fu), Some(tu)) = (from_unit, to_unit)
                && fu != tu
                && !conn.suppress_unit_conversion
            {
                let find = |name: &str| -> Option<&Unit> {
                    structure
                        .units
                        .iter()
                        .find(|u| u.name == name)
                        .or_else(|| fmd.unit(name))
                        .or_else(|| tmd.unit(name))
                };
                match (find(&fu), find(&tu)) {
                    (Some(a), Some(b)) => match conversion(a, b) {
                        Some(c) => map = c,
                        None => {
                            problems.push(Problem::at(
                                conn.location.clone(),
                                format!(
                                    "{label}: units '{fu}' and '{tu}' have different dimensions"
                                ),
                            ));
                            ok = false;
                        }
                    },
                    (a, _) => {
                        let missing = if a.is_none() { fu } else { tu };
                        problems.push(Problem::at(conn.location.clone(), format!("{label}: unit '{missing}' is not defined in <ssd:Units> or the FMUs' UnitDefinitions")));
                        ok = false;
                    }
                }
            }
        }
        if let Some(t) = conn.transformation {
            if ty != ScalarType::Real {
                problems.push(Problem::at(
                    conn.location.clone(),
                    format!("{label}: LinearTransformation on a {ty} connection is not supported"),
                ));
                ok = false;
            } else {
                map = map.then(Affine {
                    factor: t.factor,
                    offset: t.offset,
                });
            }
        }
        if let Some(first) = driven.get(&to) {
            problems.push(Problem::at(
                conn.location.clone(),
                format!(
                    "{label}: input '{}.{}' is already connected at {first}",
                    conn.end_element, tvar.name
                ),
            ));
            ok = false;
        }
        if ok {
            driven.insert(to, conn.location.clone());
            connections.push(ResolvedConnection {
                from,
                to,
                ty,
                map,
                init_only,
                location: conn.location.clone(),
            });
        }
    }

    let mut bindings = Vec::new();
    let mut bind = |ci: usize,
                    name: &str,
                    value: &Value,
                    location: &Location,
                    problems: &mut Vec<Problem>| {
        if !usable(ci) {
            return;
        }
        let cname = &structure.components[ci].name;
        let md = &fmus[components[ci].fmu].model_description;
        let Some((vi, var)) = md.variable(name) else {
            problems.push(Problem::at(
                location.clone(),
                format!(
                    "parameter binding: component '{cname}' (FMU {}) has no variable '{name}'",
                    md.model_name
                ),
            ));
            return;
        };
        if !value.fits(var.ty) {
            problems.push(Problem::at(location.clone(), format!("parameter binding {cname}.{name}: type mismatch: the value {value} is {} but the variable is {}", value.scalar_type(), var.ty)));
            return;
        }
        if !var.is_settable() {
            problems.push(Problem::at(
                location.clone(),
                format!(
                    "parameter binding {cname}.{name}: a variable with causality {} cannot be set",
                    var.causality.as_str()
                ),
            ));
            return;
        }
        bindings.push(ResolvedBinding {
            port: Port {
                component: ci,
                variable: vi,
            },
            value: value.clone(),
            location: location.clone(),
        });
    };
    for (ci, c) in structure.components.iter().enumerate() {
        for b in &c.bindings {
            bind(ci, &b.name, &b.value, &b.location, &mut problems);
        }
    }
    for b in &structure.system_bindings {
        let found = structure.components.iter().enumerate().find(|(_, c)| {
            b.name.len() > c.name.len() + 1
                && b.name.starts_with(&c.name)
                && b.name.as_bytes()[c.name.len()] == b'.'
        });
        match found {
            Some((ci, c)) => {
                let var = b.name[c.name.len() + 1..].to_string();
                bind(ci, &var, &b.value, &b.location, &mut problems)
            }
            None => problems.push(Problem::at(
                b.location.clone(),
                format!(
                    "system-level parameter '{}': no component of that name prefix",
                    b.name
                ),
            )),
        }
    }

    if problems.is_empty() {
        Ok(ResolvedSystem {
            structure,
            fmus,
            components,
            connections,
            bindings,
        })
    } else {
        Err(problems)
    }
}

fn normalize(ty: ScalarType) -> ScalarType {
    if ty == ScalarType::Enumeration {
        ScalarType::Integer
    } else {
        ty
    }
}

fn connector_unit(component: &Component, name: &str) -> Option<String> {
    component
        .connectors
        .iter()
        .find(|c| c.name == name)
        .and_then(|c| c.unit.clone())
}

fn check_connectors(c: &Component, md: &ModelDescription, problems: &mut Vec<Problem>) {
    for k in &c.connectors {
        let Some((_, var)) = md.variable(&k.name) else {
            problems.push(Problem::at(
                k.location.clone(),
                format!(
                    "component '{}': connector '{}' is not a variable of FMU {} ({})",
                    c.name,
                    k.name,
                    md.model_name,
                    md.file.display()
                ),
            ));
            continue;
        };
        let expected = match k.kind {
            ConnectorKind::Input => Causality::Input,
            ConnectorKind::Output => Causality::Output,
            ConnectorKind::Parameter => Causality::Parameter,
            ConnectorKind::CalculatedParameter => Causality::CalculatedParameter,
            ConnectorKind::InOut => {
                problems.push(Problem::at(
                    k.location.clone(),
                    format!(
                        "component '{}', connector '{}': kind inout has no FMI 2.0 counterpart",
                        c.name, k.name
                    ),
                ));
                continue;
            }
        };
        if var.causality != expected {
            problems.push(Problem::at(
                k.location.clone(),
                format!(
                    "component '{}', connector '{}': kind {} but the FMU variable has causality {}",
                    c.name,
                    k.name,
                    k.kind.as_str(),
                    var.causality.as_str()
                ),
            ));
        }
        if let Some(ty) = k.ty
            && normalize(ty) != normalize(var.ty)
        {
            problems.push(Problem::at(k.location.clone(), format!("component '{}', connector '{}': type mismatch: connector is {ty} but the FMU variable is {}", c.name, k.name, var.ty)));
        }
    }
}

fn empty_model(path: &std::path::Path) -> ModelDescription {
    ModelDescription {
        fmi_version: String::new(),
        model_name: String::new(),
        guid: String::new(),
        co_simulation: None,
        variables: Vec::new(),
        outputs: Vec::new(),
        units: Vec::new(),
        file: path.to_path_buf(),
        index: Default::default(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fmu::model_description::parse_model_description;
    use crate::ssp::parse_ssd;
    use crate::testing::{clock_md, gain_md, ssd};
    use std::path::Path;

    fn resolve_text(
        ssd_text: &str,
        models: &[(&str, String)],
    ) -> Result<ResolvedSystem, Vec<Problem>> {
        let structure = parse_ssd(ssd_text, Path::new("t.ssd"), Path::new("m")).unwrap();
        let mds = fmu_paths(&structure)
            .iter()
            .map(|p| {
                let name = p.file_name().unwrap().to_str().unwrap();
                let text = &models.iter().find(|(n, _)| *n == name).unwrap().1;
                Some(parse_model_description(text, p).unwrap())
            })
            .collect();
        resolve(structure, mds)
    }

    fn messages(problems: Vec<Problem>) -> String {
        problems
            .iter()
            .map(|p| p.to_string())
            .collect::<Vec<_>>()
            .join("\n")
    }

    #[test]
    fn single_instance_fmus_cannot_serve_two_components() {
        let text = ssd(
            &[
                ("a", "Gain.fmu", &[("u", "input")]),
                ("b", "Gain.fmu", &[("u", "input")]),
            ],
            &[],
        );
        let once = gain_md().replace(
            "<CoSimulation ",
            "<CoSimulation canBeInstantiatedOnlyOncePerProcess=\"true\" ",
        );
        let all = messages(resolve_text(&text, &[("Gain.fmu", once)]).unwrap_err());
        assert!(
            all.contains("components a, b share FMU m/Gain.fmu"),
            "{all}"
        );
        assert!(resolve_text(&text, &[("Gain.fmu", gain_md())]).is_ok());
    }

    #[test]
    fn connector_kind_type_and_causality_are_checked() {
        let text = ssd(
            &[
                ("c", "Clock.fmu", &[("y", "input")]),
                (
                    "g",
                    "Gain.fmu",
                    &[("u", "input"), ("y", "output"), ("zz", "output")],
                ),
            ],
            &[("g", "u", "g", "y"), ("g", "y", "c", "y")],
        )
        .replace(
            "<ssd:Connector name=\"u\" kind=\"input\"><ssc:Real/>",
            "<ssd:Connector name=\"u\" kind=\"input\"><ssc:Integer/>",
        );
        let all = messages(
            resolve_text(&text, &[("Clock.fmu", clock_md()), ("Gain.fmu", gain_md())]).unwrap_err(),
        );
        for needle in [
            "component 'c', connector 'y': kind input but the FMU variable has causality output",
            "component 'g', connector 'u': type mismatch: connector is Integer but the FMU variable is Real",
            "component 'g': connector 'zz' is not a variable of FMU Gain",
            "connection g.u -> g.y: start 'g.u' has causality input, expected output",
            "connection g.u -> g.y: end 'g.y' has causality output, expected input (or parameter, set in initialization mode)",
        ] {
            assert!(all.contains(needle), "'{needle}' missing in:\n{all}");
        }
    }

    #[test]
    fn undefined_or_incompatible_units_are_reported() {
        let base = ssd(
            &[
                ("c", "Clock.fmu", &[("y", "output")]),
                ("g", "Gain.fmu", &[("u", "input")]),
            ],
            &[("c", "y", "g", "u")],
        );
        let with_units = |from: &str, to: &str| {
            base.replace(
                "<ssd:Connector name=\"y\" kind=\"output\"><ssc:Real/>",
                &format!("<ssd:Connector name=\"y\" kind=\"output\"><ssc:Real unit=\"{from}\"/>"),
            )
            .replace(
                "<ssd:Connector name=\"u\" kind=\"input\"><ssc:Real/>",
                &format!("<ssd:Connector name=\"u\" kind=\"input\"><ssc:Real unit=\"{to}\"/>"),
            )
        };
        let models = [("Clock.fmu", clock_md()), ("Gain.fmu", gain_md())];
        let all = messages(resolve_text(&with_units("s", "m"), &models).unwrap_err());
        assert!(
            all.contains("units 's' and 'm' have different dimensions"),
            "{all}"
        );
        let all = messages(resolve_text(&with_units("furlong", "m"), &models).unwrap_err());
        assert!(all.contains("unit 'furlong' is not defined"), "{all}");
        assert!(resolve_text(&with_units("m", "m"), &models).is_ok());
    }
}
