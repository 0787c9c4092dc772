//! Choosing recorded signals by name patterns: `*` matches any run of characters, `?` one
//! character, everything else (including `[` and `]` of Modelica array names) itself, so
//! `plant.q[*]` selects `plant.q[1]` … `plant.q[7]`.

use crate::error::{Error, Result};
use crate::fmu::Causality;
use crate::system::{Port, ResolvedSystem};
use crate::value::ScalarType;

/// Whether `name` matches the glob `pattern` (whole string).
pub fn glob_match(pattern: &str, name: &str) -> bool {
    let p: Vec<char> = pattern.chars().collect();
    let n: Vec<char> = name.chars().collect();
    // Iterative matcher with backtracking to the last '*'.
    let (mut pi, mut ni) = (0, 0);
    let mut star: Option<(usize, usize)> = None;
    while ni < n.len() {
        if pi < p.len() && (p[pi] == '?' || p[pi] == n[ni]) {
            pi += 1;
            ni += 1;
        } else if pi < p.len() && p[pi] == '*' {
            star = Some((pi, ni));
            pi += 1;
        } else if let Some((sp, sn)) = star {
            pi = sp + 1;
            ni = sn + 1;
            star = Some((sp, sn + 1));
        } else {
            return false;
        }
    }
    while pi < p.len() && p[pi] == '*' {
        pi += 1;
    }
    pi == p.len()
}

/// The signals to record: every variable matching one of `patterns` (in pattern order, then
/// component and variable order), or all outputs of all components when `patterns` is empty.
/// A pattern that matches nothing is an error. String outputs are recorded too (quoted CSV
/// fields); String parameters are not (a scenario text per row would swamp the file).
pub fn select_signals(system: &ResolvedSystem, patterns: &[String]) -> Result<Vec<Port>> {
    let all_ports = || {
        (0..system.components.len())
            .flat_map(move |c| {
                (0..system.model_description(c).variables.len()).map(move |v| Port {
                    component: c,
                    variable: v,
                })
            })
            .filter(|p| {
                let v = system.variable(*p);
                v.ty != ScalarType::String || v.causality == Causality::Output
            })
    };
    if patterns.is_empty() {
        return Ok(all_ports()
            .filter(|p| system.variable(*p).causality == Causality::Output)
            .collect());
    }
    let mut chosen = Vec::new();
    for pattern in patterns {
        let mut matched = false;
        for p in all_ports() {
            if glob_match(pattern, &system.port_name(p)) {
                matched = true;
                if !chosen.contains(&p) {
                    chosen.push(p);
                }
            }
        }
        if !matched {
            return Err(Error::Usage(format!(
                "signal pattern '{pattern}' matches no variable (names are component.variable)"
            )));
        }
    }
    Ok(chosen)
}

#[cfg(test)]
mod tests {
    use super::glob_match;

    #[test]
    fn brackets_are_literal_and_star_spans() {
        assert!(glob_match("plant.q[*]", "plant.q[1]"));
        assert!(glob_match("plant.q[*]", "plant.q[7]"));
        assert!(!glob_match("plant.q[*]", "plant.dq[1]"));
        assert!(glob_match("*.q[?]", "plant.q[3]"));
        assert!(glob_match("*", "a.b"));
        assert!(!glob_match("a.?", "a.bc"));
        assert!(glob_match("a*c*e", "abcde"));
    }
}
