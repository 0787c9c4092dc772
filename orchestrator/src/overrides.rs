//! Parameter values given on the command line (`run --set component.variable=value`), applied
//! over the SSD's and SSV's bindings: the way a sweep varies one system without editing it.

use crate::error::{Error, Location, Problem, Result};
use crate::system::{Port, ResolvedBinding, ResolvedSystem};
use crate::value::{ScalarType, Value, parse_xs_boolean, parse_xs_double};
use std::path::Path;
use std::str::FromStr;

/// One `component.variable=value`, the value still text (typed once the variable is known).
#[derive(Debug, Clone, PartialEq)]
pub struct Override {
    /// `component.variable`, as in the SSD (`leader_plant.mass_multiplier`, `ik.q_seed[3]`).
    pub name: String,
    pub value: String,
}

impl FromStr for Override {
    type Err = String;

    fn from_str(text: &str) -> std::result::Result<Self, Self::Err> {
        let Some((name, value)) = text.split_once('=') else {
            return Err(format!(
                "'{text}': expected component.variable=value (e.g. leader_plant.mass_multiplier=2)"
            ));
        };
        let name = name.trim();
        if name.is_empty() {
            return Err(format!(
                "'{text}': no name before '=': expected component.variable=value or system_parameter=value"
            ));
        }
        Ok(Override {
            name: name.to_owned(),
            value: value.to_owned(),
        })
    }
}

/// The value text as the variable's type, or why not.
fn typed(text: &str, ty: ScalarType) -> std::result::Result<Value, String> {
    match ty {
        ScalarType::Real => parse_xs_double(text)
            .map(Value::Real)
            .ok_or_else(|| format!("'{text}' is not a Real")),
        ScalarType::Integer | ScalarType::Enumeration => text
            .trim()
            .parse::<i32>()
            .map(Value::Integer)
            .map_err(|_| format!("'{text}' is not a 32-bit Integer")),
        ScalarType::Boolean => parse_xs_boolean(text)
            .map(Value::Boolean)
            .ok_or_else(|| format!("'{text}' is not a Boolean (true, false, 1, 0)")),
        ScalarType::String => Ok(Value::String(text.to_owned())),
    }
}

/// Replaces (or adds) the binding of every override's variable; an override naming a system
/// parameter replaces its value in every component parameter connected to it. Every problem is
/// reported, each naming the override; none is skipped.
pub fn apply(system: &mut ResolvedSystem, overrides: &[Override]) -> Result<()> {
    let origin = Location::file(Path::new("--set"));
    let mut problems = Vec::new();
    for o in overrides {
        if let Some(pi) = system.parameters.iter().position(|p| p.name == o.name) {
            if let Err(why) = set_system_parameter(system, pi, &o.value, &origin) {
                problems.push(Problem::at(
                    origin.clone(),
                    format!("--set {}: {why}", o.name),
                ));
            }
            continue;
        }
        let found = system.components.iter().enumerate().find(|(ci, _)| {
            let name = &system.structure.components[*ci].name;
            o.name.len() > name.len() + 1
                && o.name.starts_with(name.as_str())
                && o.name.as_bytes()[name.len()] == b'.'
        });
        let Some((ci, _)) = found else {
            let names: Vec<&str> = system
                .structure
                .components
                .iter()
                .map(|c| c.name.as_str())
                .collect();
            problems.push(Problem::at(
                origin.clone(),
                format!(
                    "--set {}: no component of that name (components: {}) and no system parameter of that name{}",
                    o.name,
                    names.join(", "),
                    if system.parameters.is_empty() {
                        String::new()
                    } else {
                        format!(
                            " (system parameters: {})",
                            system
                                .parameters
                                .iter()
                                .map(|p| p.name.as_str())
                                .collect::<Vec<_>>()
                                .join(", ")
                        )
                    }
                ),
            ));
            continue;
        };
        let cname = system.structure.components[ci].name.clone();
        let var_name = &o.name[cname.len() + 1..];
        let md = system.model_description(ci);
        let Some((vi, var)) = md.variable(var_name) else {
            problems.push(Problem::at(
                origin.clone(),
                format!(
                    "--set {}: component '{cname}' (FMU {}) has no variable '{var_name}'",
                    o.name, md.model_name
                ),
            ));
            continue;
        };
        if !var.is_settable() {
            problems.push(Problem::at(
                origin.clone(),
                format!(
                    "--set {}: a variable with causality {} cannot be set",
                    o.name,
                    var.causality.as_str()
                ),
            ));
            continue;
        }
        let value = match typed(&o.value, var.ty) {
            Ok(v) => v,
            Err(why) => {
                problems.push(Problem::at(
                    origin.clone(),
                    format!("--set {}: {why} (the variable is {})", o.name, var.ty),
                ));
                continue;
            }
        };
        let port = Port {
            component: ci,
            variable: vi,
        };
        system.bindings.retain(|b| b.port != port);
        system.bindings.push(ResolvedBinding {
            port,
            value,
            location: origin.clone(),
        });
    }
    if problems.is_empty() {
        Ok(())
    } else {
        Err(Error::Input(problems))
    }
}

/// System parameter `pi` set to `text` (typed by the parameter), in every connected component.
fn set_system_parameter(
    system: &mut ResolvedSystem,
    pi: usize,
    text: &str,
    origin: &Location,
) -> std::result::Result<(), String> {
    let p = &system.parameters[pi];
    let Some(ty) = p.ty else {
        return Err(format!(
            "system parameter {} declares no type and is connected to nothing",
            p.name
        ));
    };
    let value = typed(text, ty).map_err(|why| format!("{why} (the system parameter is {ty})"))?;
    let targets = p.targets.clone();
    system.bindings.retain(|b| !targets.contains(&b.port));
    for port in targets {
        system.bindings.push(ResolvedBinding {
            port,
            value: value.clone(),
            location: origin.clone(),
        });
    }
    system.parameters[pi].value = Some((value, origin.clone()));
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parses_name_and_value_at_the_first_equals_sign() {
        let o: Override = "main.scenario=a = 1".parse().unwrap();
        assert_eq!(o.name, "main.scenario");
        assert_eq!(o.value, "a = 1");
        // No dot: a system parameter's name (resolved against the system when applied).
        assert_eq!(
            "follower_base_p_world[2]=0.9"
                .parse::<Override>()
                .unwrap()
                .name,
            "follower_base_p_world[2]"
        );
        assert!(
            "=1".parse::<Override>()
                .unwrap_err()
                .contains("no name before '='")
        );
        assert!(
            "a.b"
                .parse::<Override>()
                .unwrap_err()
                .contains("component.variable=value")
        );
    }

    #[test]
    fn values_are_typed_by_the_variable() {
        assert_eq!(typed("2.5", ScalarType::Real), Ok(Value::Real(2.5)));
        assert_eq!(typed("-3", ScalarType::Integer), Ok(Value::Integer(-3)));
        assert_eq!(typed("true", ScalarType::Boolean), Ok(Value::Boolean(true)));
        assert!(typed("2.5", ScalarType::Integer).is_err());
        assert!(typed("yes", ScalarType::Boolean).is_err());
        assert!(typed("abc", ScalarType::Real).is_err());
    }
}
