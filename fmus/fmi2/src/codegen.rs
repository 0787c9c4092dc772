//! Build-time code generation from `modelDescriptions/<modelIdentifier>.xml` (feature
//! `codegen`). A block's `build.rs` calls [`generate`]; the XML stays the single source of
//! truth for value references, start values, causality and variability.
//!
//! The generated file (`$OUT_DIR/fmi2_model.rs`, pulled in by `fmi2_export::include_model!()`)
//! holds `MODEL_IDENTIFIER`, `GUID`, `static MODEL: ModelInfo` and a module `vr` of typed value
//! references: a scalar `seg_t0` becomes `vr::SEG_T0: RealRef`, a vector `q[1]..q[7]` becomes
//! `vr::Q: [RealRef; 7]` (so `q[3]` is `vr::Q[2]`).

use std::collections::{BTreeMap, HashSet};
use std::fmt::{self, Write as _};
use std::path::{Path, PathBuf};

use crate::logger::REQUIRED_CATEGORIES;
use crate::model::{Causality, Initial, VarType, Variability};
use crate::variables::MAX_VALUE_REFERENCE;

/// An error in a modelDescription, rendered as `file:line:column: message`.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct CodegenError {
    pub file: PathBuf,
    pub line: u32,
    pub column: u32,
    pub message: String,
}

impl fmt::Display for CodegenError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "{}:{}:{}: {}",
            self.file.display(),
            self.line,
            self.column,
            self.message
        )
    }
}

impl std::error::Error for CodegenError {}

/// One `<ScalarVariable>` as parsed (also used by xtask for the documentation page).
#[derive(Debug, Clone, PartialEq)]
pub struct ParsedVariable {
    pub name: String,
    pub value_reference: u32,
    pub var_type: VarType,
    pub causality: Causality,
    pub variability: Variability,
    pub initial: Initial,
    /// The `start` attribute as written.
    pub start: Option<String>,
    pub unit: Option<String>,
    pub description: Option<String>,
    /// Line of the `<ScalarVariable>` in the XML.
    pub line: u32,
}

/// The parts of a modelDescription the layer and the packer need.
#[derive(Debug, Clone, PartialEq)]
pub struct ModelDescription {
    pub file: PathBuf,
    pub model_name: String,
    pub model_identifier: String,
    pub guid: String,
    pub description: Option<String>,
    pub log_categories: Vec<String>,
    pub variables: Vec<ParsedVariable>,
}

/// Capability flags the layer implements; the XML must state exactly these (absent = the
/// standard's default, which must then equal the value here).
const CAPABILITIES: &[(&str, &str, &str)] = &[
    // (attribute, required value, standard default)
    ("needsExecutionTool", "false", "false"),
    ("canHandleVariableCommunicationStepSize", "true", "false"),
    ("canInterpolateInputs", "false", "false"),
    ("maxOutputDerivativeOrder", "0", "0"),
    ("canRunAsynchronuously", "false", "false"),
    ("canBeInstantiatedOnlyOncePerProcess", "false", "false"),
    ("canNotUseMemoryManagementFunctions", "true", "false"),
    ("canGetAndSetFMUstate", "true", "false"),
    ("canSerializeFMUstate", "true", "false"),
    ("providesDirectionalDerivative", "false", "false"),
];

/// For a block's build.rs: finds `modelDescriptions/<model_identifier>.xml` in the nearest
/// ancestor of the crate directory, writes `$OUT_DIR/fmi2_model.rs` and tells cargo to
/// rerun on changes. On a malformed XML prints `file:line:column: message` and exits 1, so
/// the build fails naming the place.
pub fn generate(model_identifier: &str) {
    if let Err(message) = try_generate(model_identifier) {
        eprintln!("error: {message}");
        std::process::exit(1);
    }
}

fn try_generate(model_identifier: &str) -> Result<(), String> {
    let manifest_dir = std::env::var_os("CARGO_MANIFEST_DIR")
        .map(PathBuf::from)
        .ok_or("CARGO_MANIFEST_DIR is not set (call generate from build.rs)")?;
    let out_dir = std::env::var_os("OUT_DIR")
        .map(PathBuf::from)
        .ok_or("OUT_DIR is not set (call generate from build.rs)")?;
    let xml = find_model_description(&manifest_dir, model_identifier)?;
    println!("cargo:rerun-if-changed={}", xml.display());
    generate_file(&xml, &out_dir, model_identifier)
}

/// Parses `xml`, checks its modelIdentifier and writes `<out_dir>/fmi2_model.rs`.
pub fn generate_file(xml: &Path, out_dir: &Path, model_identifier: &str) -> Result<(), String> {
    let model = parse_file(xml).map_err(|e| e.to_string())?;
    if model.model_identifier != model_identifier {
        return Err(format!(
            "{}: CoSimulation modelIdentifier is '{}', the build asked for '{model_identifier}'",
            xml.display(),
            model.model_identifier
        ));
    }
    let code = render(&model).map_err(|e| e.to_string())?;
    let out = out_dir.join("fmi2_model.rs");
    std::fs::write(&out, code).map_err(|e| format!("writing {}: {e}", out.display()))
}

/// `<ancestor of start>/modelDescriptions/<id>.xml`, nearest ancestor first.
pub fn find_model_description(start: &Path, model_identifier: &str) -> Result<PathBuf, String> {
    let relative = Path::new("modelDescriptions").join(format!("{model_identifier}.xml"));
    start
        .ancestors()
        .map(|dir| dir.join(&relative))
        .find(|candidate| candidate.is_file())
        .ok_or_else(|| {
            format!(
                "no {} in {} or any parent directory",
                relative.display(),
                start.display()
            )
        })
}

pub fn parse_file(path: &Path) -> Result<ModelDescription, CodegenError> {
    let text = std::fs::read_to_string(path).map_err(|e| CodegenError {
        file: path.to_owned(),
        line: 0,
        column: 0,
        message: format!("cannot read: {e}"),
    })?;
    parse(&text, path)
}

pub fn parse(text: &str, file: &Path) -> Result<ModelDescription, CodegenError> {
    let doc = roxmltree::Document::parse(text).map_err(|e| {
        let pos = e.pos();
        CodegenError {
            file: file.to_owned(),
            line: pos.row,
            column: pos.col,
            message: format!("malformed XML: {e}"),
        }
    })?;
    let err = |node: roxmltree::Node<'_, '_>, message: String| {
        let pos = doc.text_pos_at(node.range().start);
        CodegenError {
            file: file.to_owned(),
            line: pos.row,
            column: pos.col,
            message,
        }
    };
    let root = doc.root_element();
    if root.tag_name().name() != "fmiModelDescription" {
        return Err(err(
            root,
            "root element must be <fmiModelDescription>".into(),
        ));
    }
    if root.attribute("fmiVersion") != Some("2.0") {
        return Err(err(root, "fmiVersion must be \"2.0\"".into()));
    }
    let required = |node: roxmltree::Node<'_, '_>, attr: &str| {
        node.attribute(attr).map(str::to_owned).ok_or_else(|| {
            err(
                node,
                format!("<{}> lacks attribute {attr}", node.tag_name().name()),
            )
        })
    };
    let model_name = required(root, "modelName")?;
    let guid = required(root, "guid")?;
    let child = |name: &str| root.children().find(|n| n.has_tag_name(name));
    if let Some(me) = child("ModelExchange") {
        return Err(err(
            me,
            "this layer exports Co-Simulation only: remove <ModelExchange>".into(),
        ));
    }
    let cs = child("CoSimulation").ok_or_else(|| err(root, "no <CoSimulation> element".into()))?;
    let model_identifier = required(cs, "modelIdentifier")?;
    for &(attr, want, default) in CAPABILITIES {
        let got = cs.attribute(attr).unwrap_or(default);
        if got != want {
            return Err(err(
                cs,
                format!(
                    "CoSimulation {attr}=\"{got}\" but the export layer implements {attr}=\"{want}\""
                ),
            ));
        }
    }

    let mut log_categories = Vec::new();
    if let Some(cats) = child("LogCategories") {
        for cat in cats.children().filter(|n| n.has_tag_name("Category")) {
            log_categories.push(required(cat, "name")?);
        }
    }
    for needed in REQUIRED_CATEGORIES {
        if !log_categories.iter().any(|c| c == needed) {
            return Err(err(
                child("LogCategories").unwrap_or(root),
                format!("<LogCategories> must list \"{needed}\" (the export layer logs under it)"),
            ));
        }
    }

    let vars_node =
        child("ModelVariables").ok_or_else(|| err(root, "no <ModelVariables> element".into()))?;
    let mut variables = Vec::new();
    let mut names = HashSet::new();
    let mut refs = HashSet::new();
    for sv in vars_node
        .children()
        .filter(|n| n.has_tag_name("ScalarVariable"))
    {
        let name = required(sv, "name")?;
        if !names.insert(name.clone()) {
            return Err(err(sv, format!("variable name '{name}' is used twice")));
        }
        let vr_text = required(sv, "valueReference")?;
        let value_reference: u32 = vr_text
            .parse()
            .ok()
            .filter(|&vr| vr <= MAX_VALUE_REFERENCE)
            .ok_or_else(|| {
                err(sv, format!("'{name}': valueReference '{vr_text}' is not an integer in 0..={MAX_VALUE_REFERENCE}"))
            })?;
        let causality = match sv.attribute("causality").unwrap_or("local") {
            "parameter" => Causality::Parameter,
            "calculatedParameter" => Causality::CalculatedParameter,
            "input" => Causality::Input,
            "output" => Causality::Output,
            "local" => Causality::Local,
            "independent" => Causality::Independent,
            other => return Err(err(sv, format!("'{name}': unknown causality '{other}'"))),
        };
        let variability = match sv.attribute("variability").unwrap_or("continuous") {
            "constant" => Variability::Constant,
            "fixed" => Variability::Fixed,
            "tunable" => Variability::Tunable,
            "discrete" => Variability::Discrete,
            "continuous" => Variability::Continuous,
            other => return Err(err(sv, format!("'{name}': unknown variability '{other}'"))),
        };
        let type_node = sv
            .children()
            .find(|n| n.is_element() && n.tag_name().name() != "Annotations")
            .ok_or_else(|| {
                err(
                    sv,
                    format!("'{name}' has no type element (Real, Integer, ...)"),
                )
            })?;
        let var_type = match type_node.tag_name().name() {
            "Real" => VarType::Real,
            "Integer" | "Enumeration" => VarType::Integer,
            "Boolean" => VarType::Boolean,
            "String" => VarType::String,
            other => return Err(err(type_node, format!("'{name}': unknown type <{other}>"))),
        };
        if !refs.insert((var_type as u8, value_reference)) {
            return Err(err(
                sv,
                format!(
                    "'{name}': {var_type:?} valueReference {value_reference} is used twice (aliases are not supported)"
                ),
            ));
        }
        let default_initial = match (causality, variability) {
            (Causality::Input | Causality::Independent, _) => Initial::None,
            (Causality::Parameter, _) => Initial::Exact,
            (_, Variability::Constant) => Initial::Exact,
            _ => Initial::Calculated,
        };
        let initial = match sv.attribute("initial") {
            None => default_initial,
            Some("exact") => Initial::Exact,
            Some("approx") => Initial::Approx,
            Some("calculated") => Initial::Calculated,
            Some(other) => return Err(err(sv, format!("'{name}': unknown initial '{other}'"))),
        };
        let start = type_node.attribute("start").map(str::to_owned);
        let needs_start =
            matches!(initial, Initial::Exact | Initial::Approx) || causality == Causality::Input;
        if needs_start && start.is_none() {
            return Err(err(type_node, format!("'{name}' needs a start value")));
        }
        if let Some(s) = &start {
            let ok = match var_type {
                VarType::Real => parse_real(s).is_some(),
                VarType::Integer => s.trim().parse::<i32>().is_ok(),
                VarType::Boolean => parse_bool(s).is_some(),
                VarType::String => true,
            };
            if !ok {
                return Err(err(
                    type_node,
                    format!("'{name}': start '{s}' is not a valid {var_type:?}"),
                ));
            }
        }
        let unit = type_node.attribute("unit").map(str::to_owned);
        if var_type == VarType::Real
            && unit.is_none()
            && type_node.attribute("declaredType").is_none()
        {
            return Err(err(
                type_node,
                format!("Real '{name}' has no unit (use unit=\"1\" for dimensionless values)"),
            ));
        }
        variables.push(ParsedVariable {
            name,
            value_reference,
            var_type,
            causality,
            variability,
            initial,
            start,
            unit,
            description: sv.attribute("description").map(str::to_owned),
            line: doc.text_pos_at(sv.range().start).row,
        });
    }
    Ok(ModelDescription {
        file: file.to_owned(),
        model_name,
        model_identifier,
        guid,
        description: root.attribute("description").map(str::to_owned),
        log_categories,
        variables,
    })
}

fn parse_real(s: &str) -> Option<f64> {
    match s.trim() {
        "INF" | "inf" => Some(f64::INFINITY),
        "-INF" | "-inf" => Some(f64::NEG_INFINITY),
        "NaN" => Some(f64::NAN),
        t => t.parse().ok(),
    }
}

fn parse_bool(s: &str) -> Option<bool> {
    match s.trim() {
        "true" | "1" => Some(true),
        "false" | "0" => Some(false),
        _ => None,
    }
}

/// `q_des[3]` → ("q_des", Some(3)); `seg_t0` → ("seg_t0", None).
fn split_index(name: &str) -> (&str, Option<usize>) {
    if let Some(open) = name.find('[')
        && let Some(inner) = name[open + 1..].strip_suffix(']')
        && let Ok(i) = inner.parse::<usize>()
    {
        return (&name[..open], Some(i));
    }
    (name, None)
}

/// A Rust constant name: upper case, non-alphanumerics as `_`, never starting with a digit.
fn const_name(base: &str) -> String {
    let mut out: String = base
        .chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() {
                c.to_ascii_uppercase()
            } else {
                '_'
            }
        })
        .collect();
    if out.is_empty() || out.starts_with(|c: char| c.is_ascii_digit()) {
        out.insert_str(0, "V_");
    }
    out
}

fn ref_type(ty: VarType) -> &'static str {
    match ty {
        VarType::Real => "RealRef",
        VarType::Integer => "IntegerRef",
        VarType::Boolean => "BooleanRef",
        VarType::String => "StringRef",
    }
}

fn real_literal(x: f64) -> String {
    if x.is_nan() {
        "f64::NAN".into()
    } else if x == f64::INFINITY {
        "f64::INFINITY".into()
    } else if x == f64::NEG_INFINITY {
        "f64::NEG_INFINITY".into()
    } else {
        format!("{x:?}_f64")
    }
}

/// The Rust source of the generated module.
pub fn render(model: &ModelDescription) -> Result<String, CodegenError> {
    let err = |line: u32, message: String| CodegenError {
        file: model.file.clone(),
        line,
        column: 1,
        message,
    };
    let mut code = String::new();
    let w = &mut code;
    let _ = writeln!(
        w,
        "// @generated by fmi2_export::codegen from {}. Do not edit.",
        model
            .file
            .file_name()
            .map(|f| f.to_string_lossy())
            .unwrap_or_default()
    );
    let _ = writeln!(
        w,
        "#[allow(dead_code)]\npub const MODEL_IDENTIFIER: &str = {:?};",
        model.model_identifier
    );
    let _ = writeln!(
        w,
        "#[allow(dead_code)]\npub const GUID: &str = {:?};",
        model.guid
    );
    let _ = writeln!(
        w,
        "// Start values are copied from the XML as written (e.g. 3.14159…), not computed.\n#[allow(clippy::approx_constant)]\npub static MODEL: ::fmi2_export::ModelInfo = ::fmi2_export::ModelInfo {{"
    );
    let _ = writeln!(w, "    model_identifier: {:?},", model.model_identifier);
    let _ = writeln!(w, "    model_name: {:?},", model.model_name);
    let _ = writeln!(w, "    guid: {:?},", model.guid);
    let _ = writeln!(w, "    log_categories: &{:?},", model.log_categories);
    let _ = writeln!(w, "    variables: &[");
    for v in &model.variables {
        let start = match (&v.start, v.var_type) {
            (None, _) => "Start::None".to_owned(),
            (Some(s), VarType::Real) => format!(
                "Start::Real({})",
                real_literal(parse_real(s).unwrap_or(0.0))
            ),
            (Some(s), VarType::Integer) => {
                format!("Start::Integer({})", s.trim().parse::<i32>().unwrap_or(0))
            }
            (Some(s), VarType::Boolean) => {
                format!("Start::Boolean({})", parse_bool(s).unwrap_or(false))
            }
            (Some(s), VarType::String) => format!("Start::String({s:?})"),
        };
        let _ = writeln!(
            w,
            "        ::fmi2_export::VarDef {{ name: {:?}, value_reference: {}, var_type: ::fmi2_export::VarType::{:?}, causality: ::fmi2_export::Causality::{:?}, variability: ::fmi2_export::Variability::{:?}, initial: ::fmi2_export::Initial::{:?}, start: ::fmi2_export::{start} }},",
            v.name, v.value_reference, v.var_type, v.causality, v.variability, v.initial
        );
    }
    let _ = writeln!(w, "    ],\n}};");

    // Group `base[i]` entries into vectors; everything else is a scalar.
    struct Group {
        var_type: VarType,
        line: u32,
        entries: BTreeMap<usize, u32>,
        scalar: Option<u32>,
        doc: String,
    }
    let mut groups: BTreeMap<String, (String, Group)> = BTreeMap::new();
    let mut order = Vec::new();
    for v in &model.variables {
        let (base, index) = split_index(&v.name);
        let cname = const_name(base);
        let group = match groups.get_mut(&cname) {
            Some((first_base, g)) => {
                if first_base != base
                    || g.var_type != v.var_type
                    || g.scalar.is_some()
                    || index.is_none()
                {
                    return Err(err(
                        v.line,
                        format!(
                            "'{}' maps to the constant vr::{cname}, which '{first_base}' (line {}) already uses",
                            v.name, g.line
                        ),
                    ));
                }
                g
            }
            None => {
                order.push(cname.clone());
                let doc = format!(
                    "`{}`: {:?} {:?}{}{}",
                    if index.is_some() {
                        format!("{base}[..]")
                    } else {
                        base.to_owned()
                    },
                    v.causality,
                    v.var_type,
                    v.unit
                        .as_deref()
                        .map(|u| format!(" [{u}]"))
                        .unwrap_or_default(),
                    v.description
                        .as_deref()
                        .map(|d| format!(" — {d}"))
                        .unwrap_or_default(),
                );
                &mut groups
                    .entry(cname.clone())
                    .or_insert((
                        base.to_owned(),
                        Group {
                            var_type: v.var_type,
                            line: v.line,
                            entries: BTreeMap::new(),
                            scalar: None,
                            doc,
                        },
                    ))
                    .1
            }
        };
        match index {
            None => group.scalar = Some(v.value_reference),
            Some(i) => {
                if group.entries.insert(i, v.value_reference).is_some() {
                    return Err(err(v.line, format!("'{}' appears twice", v.name)));
                }
            }
        }
    }
    let _ = writeln!(
        w,
        "/// Value references, typed by variable type; vectors are 0-based arrays of `name[1..n]`.\n#[allow(dead_code)]\npub mod vr {{\n    #[allow(unused_imports)]\n    use ::fmi2_export::{{BooleanRef, IntegerRef, RealRef, StringRef}};"
    );
    for cname in order {
        let (base, g) = &groups[&cname];
        let ty = ref_type(g.var_type);
        let _ = writeln!(w, "    /// {}", g.doc.replace('\n', " "));
        if let Some(vr) = g.scalar {
            let _ = writeln!(w, "    pub const {cname}: {ty} = {ty}({vr});");
        } else {
            let n = g.entries.len();
            if g.entries.keys().copied().ne(1..=n) {
                return Err(err(
                    g.line,
                    format!(
                        "vector '{base}' must have entries {base}[1]..{base}[{n}] without gaps, found indices {:?}",
                        g.entries.keys().collect::<Vec<_>>()
                    ),
                ));
            }
            let items: Vec<String> = g.entries.values().map(|vr| format!("{ty}({vr})")).collect();
            let _ = writeln!(
                w,
                "    pub const {cname}: [{ty}; {n}] = [{}];",
                items.join(", ")
            );
        }
    }
    let _ = writeln!(w, "}}");
    Ok(code)
}

#[cfg(test)]
mod tests {
    use super::*;

    const GOOD: &str = r#"<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="T" guid="{g}">
  <CoSimulation modelIdentifier="T" canHandleVariableCommunicationStepSize="true"
    canNotUseMemoryManagementFunctions="true" canGetAndSetFMUstate="true" canSerializeFMUstate="true"/>
  <LogCategories>
    <Category name="logEvents"/><Category name="logStatusWarning"/><Category name="logStatusError"/>
    <Category name="logStatusFatal"/><Category name="logAll"/>
  </LogCategories>
  <ModelVariables>
    <ScalarVariable name="gain" valueReference="0" causality="parameter" variability="fixed"><Real start="2" unit="1"/></ScalarVariable>
    <ScalarVariable name="u[1]" valueReference="1" causality="input"><Real start="0" unit="m"/></ScalarVariable>
    <ScalarVariable name="u[2]" valueReference="2" causality="input"><Real start="0" unit="m"/></ScalarVariable>
    <ScalarVariable name="y" valueReference="3" causality="output"><Real unit="m"/></ScalarVariable>
    <ScalarVariable name="ok" valueReference="0" causality="output"><Boolean/></ScalarVariable>
  </ModelVariables>
</fmiModelDescription>"#;

    fn parse_str(text: &str) -> Result<ModelDescription, CodegenError> {
        parse(text, Path::new("T.xml"))
    }

    #[test]
    fn renders_scalars_and_vectors() {
        let code = render(&parse_str(GOOD).unwrap()).unwrap();
        assert!(
            code.contains("pub const GAIN: RealRef = RealRef(0);"),
            "{code}"
        );
        assert!(
            code.contains("pub const U: [RealRef; 2] = [RealRef(1), RealRef(2)];"),
            "{code}"
        );
        assert!(
            code.contains("pub const OK: BooleanRef = BooleanRef(0);"),
            "{code}"
        );
        assert!(code.contains("Start::Real(2.0_f64)"), "{code}");
        assert!(
            code.contains("initial: ::fmi2_export::Initial::Calculated"),
            "{code}"
        );
    }

    #[test]
    fn malformed_xml_names_file_and_line() {
        let broken = GOOD.replace("</ModelVariables>", "");
        let e = parse_str(&broken).unwrap_err();
        assert_eq!(e.file, Path::new("T.xml"));
        assert!(e.line > 1, "{e}");
        assert!(e.to_string().starts_with("T.xml:"), "{e}");
    }

    #[test]
    fn refuses_wrong_capabilities_missing_units_and_gaps() {
        let e = parse_str(&GOOD.replace(r#"canSerializeFMUstate="true""#, "")).unwrap_err();
        assert!(e.message.contains("canSerializeFMUstate"), "{e}");
        let e = parse_str(&GOOD.replace(r#"<Real unit="m"/>"#, "<Real/>")).unwrap_err();
        assert!(e.message.contains("no unit") && e.line == 13, "{e}");
        let gap = GOOD.replace(r#"name="u[2]""#, r#"name="u[3]""#);
        let e = render(&parse_str(&gap).unwrap()).unwrap_err();
        assert!(e.message.contains("without gaps"), "{e}");
        let e = parse_str(&GOOD.replace(r#"<Category name="logAll"/>"#, "")).unwrap_err();
        assert!(e.message.contains("logAll"), "{e}");
    }

    #[test]
    fn generate_file_writes_the_module_or_names_the_problem() {
        let dir = tempfile::tempdir().unwrap();
        let xml = dir.path().join("T.xml");
        std::fs::write(&xml, GOOD).unwrap();
        generate_file(&xml, dir.path(), "T").unwrap();
        let code = std::fs::read_to_string(dir.path().join("fmi2_model.rs")).unwrap();
        assert!(
            code.contains("pub const MODEL_IDENTIFIER: &str = \"T\";"),
            "{code}"
        );
        let e = generate_file(&xml, dir.path(), "Other").unwrap_err();
        assert!(e.contains("modelIdentifier is 'T'"), "{e}");
        std::fs::write(&xml, GOOD.replace("<ModelVariables>", "<ModelVariables")).unwrap();
        let e = generate_file(&xml, dir.path(), "T").unwrap_err();
        assert!(e.starts_with(&format!("{}:", xml.display())), "{e}");
    }

    #[test]
    fn parameters_need_start_values() {
        let e = parse_str(&GOOD.replace(r#"<Real start="2" unit="1"/>"#, r#"<Real unit="1"/>"#))
            .unwrap_err();
        assert!(e.message.contains("'gain' needs a start value"), "{e}");
    }
}
