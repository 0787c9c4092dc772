//! Reader of SSP 1.0 parameter values: `ssv:ParameterSet` inline in an SSD or in an `.ssv` file.

use super::model::ParameterValue;
use super::xml::*;
use crate::error::{Location, Problem};
use crate::value::{Value, parse_xs_boolean, parse_xs_double};
use roxmltree::Node;
use std::collections::HashMap;
use std::path::Path;

/// Reads an `.ssv` file.
pub fn read_ssv_file(path: &Path) -> Result<Vec<ParameterValue>, Vec<Problem>> {
    let text = read_regular_file(path, MAX_XML_FILE_BYTES, "MAX_XML_FILE_BYTES").map_err(|e| {
        vec![Problem::at(
            Location::file(path),
            format!("cannot read parameter values file: {e}"),
        )]
    })?;
    let doc = parse_document(&text, path).map_err(|p| vec![p])?;
    let root = doc.root_element();
    if !is(root, SSV_NS, "ParameterSet") {
        return Err(vec![Problem::at(
            location_of(root, path),
            format!(
                "root element is <{}>; expected <ssv:ParameterSet> in {SSV_NS}",
                root.tag_name().name()
            ),
        )]);
    }
    read_parameter_set(root, path)
}

/// Reads the parameters of one `ssv:ParameterSet` element.
pub fn read_parameter_set(set: Node, file: &Path) -> Result<Vec<ParameterValue>, Vec<Problem>> {
    let mut values: Vec<ParameterValue> = Vec::new();
    let mut problems = Vec::new();
    if set.attribute("version").is_some_and(|v| v != "1.0") {
        problems.push(Problem::at(
            location_of(set, file),
            "ssv:ParameterSet version must be 1.0",
        ));
    }
    unexpected_children(set, SET_CHILDREN, file, &mut problems);
    for a in children(set, SSV_NS, "Annotations") {
        unexpected_children(a, &[(SSC_NS, "Annotation")], file, &mut problems);
    }
    // Name → index in `values`, for duplicates.
    let mut seen: HashMap<String, usize> = HashMap::new();
    for params in children(set, SSV_NS, "Parameters") {
        unexpected_children(params, &[(SSV_NS, "Parameter")], file, &mut problems);
        for p in children(params, SSV_NS, "Parameter") {
            match read_parameter(p, file, &mut problems) {
                Ok(v) => match seen.get(&v.name) {
                    Some(&i) if values[i].value != v.value => problems.push(Problem::at(
                        v.location.clone(),
                        format!(
                            "parameter '{}' = {} conflicts with {} set at {}",
                            v.name, v.value, values[i].value, values[i].location
                        ),
                    )),
                    Some(_) => {} // the same value again
                    None => {
                        seen.insert(v.name.clone(), values.len());
                        values.push(v);
                    }
                },
                Err(e) => problems.push(e),
            }
        }
    }
    if problems.is_empty() {
        Ok(values)
    } else {
        Err(problems)
    }
}

/// The children SSP 1.0 allows in an `ssv:ParameterSet` and an `ssv:Parameter`.
const SET_CHILDREN: &[(&str, &str)] = &[
    (SSV_NS, "Parameters"),
    (SSV_NS, "Enumerations"),
    (SSV_NS, "Units"),
    (SSV_NS, "Annotations"),
];
const PARAMETER_CHILDREN: &[(&str, &str)] = &[
    (SSV_NS, "Real"),
    (SSV_NS, "Integer"),
    (SSV_NS, "Boolean"),
    (SSV_NS, "String"),
    (SSV_NS, "Enumeration"),
    (SSV_NS, "Binary"),
    (SSV_NS, "Annotations"),
];

fn read_parameter(
    p: Node,
    file: &Path,
    problems: &mut Vec<Problem>,
) -> Result<ParameterValue, Problem> {
    let name = required_attr(p, "name", file)?.to_string();
    let location = location_of(p, file);
    unexpected_children(p, PARAMETER_CHILDREN, file, problems);
    unexpected_attributes(p, &["name"], file, problems);
    let typed = p
        .children()
        .find(|c| c.is_element() && PARAMETER_CHILDREN[..6].iter().any(|&(ns, n)| is(*c, ns, n)))
        .ok_or_else(|| {
            Problem::at(
                location.clone(),
                format!("parameter '{name}' has no value element (ssv:Real, ssv:Integer, ...)"),
            )
        })?;
    let text = required_attr(typed, "value", file)?;
    unexpected_attributes(
        typed,
        &["value", "unit", "mime-type", "source"],
        file,
        problems,
    );
    let bad = |what: &str| {
        Problem::at(
            location.clone(),
            format!("parameter '{name}': value \"{text}\" is not {what}"),
        )
    };
    let value = match typed.tag_name().name() {
        "Real" => Value::Real(parse_xs_double(text).ok_or_else(|| bad("a number"))?),
        "Integer" => Value::Integer(text.trim().parse().map_err(|_| bad("a 32-bit integer"))?),
        "Boolean" => Value::Boolean(parse_xs_boolean(text).ok_or_else(|| bad("a boolean"))?),
        "String" => Value::String(text.to_string()),
        other => {
            return Err(Problem::at(
                location,
                format!("parameter '{name}': <ssv:{other}> values are not supported"),
            ));
        }
    };
    Ok(ParameterValue {
        name,
        value,
        location,
    })
}
