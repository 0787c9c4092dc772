//! Reader of SSP 1.0 parameter values: `ssv:ParameterSet` inline in an SSD or in an `.ssv` file.

use super::model::ParameterValue;
use super::xml::*;
use crate::error::{Location, Problem};
use crate::value::{Value, parse_xs_boolean, parse_xs_double};
use roxmltree::Node;
use std::path::Path;

/// Reads an `.ssv` file.
pub fn read_ssv_file(path: &Path) -> Result<Vec<ParameterValue>, Vec<Problem>> {
    let text = std::fs::read_to_string(path).map_err(|e| {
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
    let mut values = Vec::new();
    let mut problems = Vec::new();
    if set.attribute("version").is_some_and(|v| v != "1.0") {
        problems.push(Problem::at(
            location_of(set, file),
            "ssv:ParameterSet version must be 1.0",
        ));
    }
    for params in children(set, SSV_NS, "Parameters") {
        for p in children(params, SSV_NS, "Parameter") {
            match read_parameter(p, file) {
                Ok(v) => values.push(v),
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

fn read_parameter(p: Node, file: &Path) -> Result<ParameterValue, Problem> {
    let name = required_attr(p, "name", file)?.to_string();
    let location = location_of(p, file);
    let typed = p
        .children()
        .find(|c| c.is_element() && c.tag_name().namespace() == Some(SSV_NS))
        .ok_or_else(|| {
            Problem::at(
                location.clone(),
                format!("parameter '{name}' has no value element (ssv:Real, ssv:Integer, ...)"),
            )
        })?;
    let text = required_attr(typed, "value", file)?;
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
