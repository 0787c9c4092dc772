//! Axes expanded into runs: each group of zipped axes gives a list of value tuples, and the groups
//! form a grid (the first group varies slowest).

use super::key::CaseKey;
use super::spec::{AxisSpec, MAX_CASES};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// What an axis sets.
#[derive(Debug, Clone, PartialEq)]
pub enum Target {
    /// `component.variable` names, all set to the axis value.
    Parameters(Vec<String>),
    /// A field path in the scenario TOML (dotted keys, arrays by 1-based index).
    Scenario(String),
    /// The base system of the run (a path relative to the sweep file).
    System,
    /// Nothing: the axis only labels the rows (zipped with axes that set something, e.g. a
    /// waypoint count beside the spacing that gives it).
    Label,
}

#[derive(Debug, Clone, PartialEq)]
pub struct Axis {
    pub name: String,
    pub target: Target,
    pub values: Vec<toml::Value>,
    group: String,
}

/// One run of the sweep: a value per axis (in axis order).
#[derive(Debug, Clone, PartialEq)]
pub struct Case {
    /// 0-based position in the expanded sweep (the table's order).
    pub index: usize,
    pub values: Vec<toml::Value>,
    /// Identifies the case across re-runs: the axis names and values as JSON (`key`).
    pub key: CaseKey,
}

/// A value as the table and `--set` write it: numbers in the shortest form that reads back the
/// same (so `0.1` stays `0.1`), strings as they are.
pub fn value_text(v: &toml::Value) -> String {
    match v {
        toml::Value::Float(f) => format!("{f:?}"),
        toml::Value::Integer(i) => i.to_string(),
        toml::Value::Boolean(b) => b.to_string(),
        toml::Value::String(s) => s.clone(),
        other => other.to_string(),
    }
}

fn values_of(axis: &AxisSpec, name: &str) -> Result<Vec<toml::Value>, String> {
    let given = [
        axis.values.is_some(),
        axis.range.is_some(),
        axis.linspace.is_some(),
        axis.random.is_some(),
    ];
    if given.iter().filter(|g| **g).count() != 1 {
        return Err(format!(
            "axis '{name}': give exactly one of values, range, linspace, random"
        ));
    }
    let too_many = |n: usize| {
        format!("axis '{name}': {n} values, more than the limit of {MAX_CASES} runs per sweep")
    };
    if let Some(v) = &axis.values {
        if v.is_empty() {
            return Err(format!("axis '{name}': values is empty"));
        }
        if let Some(bad) = v.iter().find(|x| {
            !matches!(
                x,
                toml::Value::Float(_)
                    | toml::Value::Integer(_)
                    | toml::Value::Boolean(_)
                    | toml::Value::String(_)
            )
        }) {
            return Err(format!(
                "axis '{name}': value {bad} is not a number, boolean or string"
            ));
        }
        if v.len() > MAX_CASES {
            return Err(too_many(v.len()));
        }
        return Ok(v.clone());
    }
    if let Some(r) = &axis.range {
        if !(r.start.is_finite() && r.stop.is_finite() && r.step.is_finite() && r.step > 0.0) {
            return Err(format!(
                "axis '{name}': range needs finite start and stop and a finite step > 0"
            ));
        }
        let span = (r.stop - r.start) / r.step;
        if span < -1e-6 {
            return Err(format!(
                "axis '{name}': range stop {} is below start {}",
                r.stop, r.start
            ));
        }
        let n = (span + 1e-6).floor() + 1.0;
        if n > MAX_CASES as f64 {
            return Err(too_many(n as usize));
        }
        return Ok((0..n as usize)
            .map(|k| toml::Value::Float(r.start + k as f64 * r.step))
            .collect());
    }
    if let Some(l) = &axis.linspace {
        if !(l.start.is_finite() && l.stop.is_finite()) || l.num == 0 {
            return Err(format!(
                "axis '{name}': linspace needs finite start and stop and num >= 1"
            ));
        }
        if l.num > MAX_CASES {
            return Err(too_many(l.num));
        }
        return Ok((0..l.num)
            .map(|k| {
                let f = if l.num == 1 {
                    0.0
                } else {
                    k as f64 / (l.num - 1) as f64
                };
                toml::Value::Float(if k + 1 == l.num {
                    l.stop
                } else {
                    l.start + f * (l.stop - l.start)
                })
            })
            .collect());
    }
    let r = axis.random.as_ref().expect("one of the four");
    if !(r.min.is_finite() && r.max.is_finite() && r.min < r.max) || r.samples == 0 {
        return Err(format!(
            "axis '{name}': random needs finite min < max and samples >= 1"
        ));
    }
    if r.samples > MAX_CASES {
        return Err(too_many(r.samples));
    }
    let mut rng = ChaCha8Rng::seed_from_u64(r.seed);
    Ok((0..r.samples)
        .map(|_| toml::Value::Float(r.min + rng.random::<f64>() * (r.max - r.min)))
        .collect())
}

/// The axes of a sweep file, checked.
pub fn axes(specs: &[AxisSpec]) -> Result<Vec<Axis>, String> {
    let mut out: Vec<Axis> = Vec::new();
    for (i, a) in specs.iter().enumerate() {
        let target = match (&a.parameter, &a.scenario) {
            (None, None) if a.system => Target::System,
            _ if a.system => {
                return Err(format!(
                    "axis {}: a system axis sets no parameter or scenario field",
                    i + 1
                ));
            }
            (Some(p), None) => {
                let names = p.names();
                if names.is_empty() {
                    return Err(format!("axis {}: parameter list is empty", i + 1));
                }
                // Each name is a system parameter or component.variable: checked against the
                // base system when the sweep is planned (`sweep::check_names`).
                Target::Parameters(names)
            }
            (None, Some(field)) => Target::Scenario(field.clone()),
            (None, None) if a.name.is_some() => Target::Label,
            (None, None) => {
                return Err(format!(
                    "axis {}: give a parameter (component.variable or a system parameter), a scenario field, or a name for a label-only axis",
                    i + 1
                ));
            }
            (Some(_), Some(_)) => {
                return Err(format!(
                    "axis {}: give one of parameter (component.variable) and scenario (a field path), not both",
                    i + 1
                ));
            }
        };
        let name = a.name.clone().unwrap_or_else(|| match &target {
            Target::Parameters(n) => n[0].clone(),
            Target::Scenario(f) => format!("scenario.{f}"),
            Target::System => "system".to_string(),
            Target::Label => unreachable!("a label axis has a name"),
        });
        if out.iter().any(|x| x.name == name) {
            return Err(format!("two axes are named '{name}'"));
        }
        let values = values_of(a, &name)?;
        let group = a.group.clone().unwrap_or_else(|| format!("\u{0}axis{i}"));
        out.push(Axis {
            name,
            target,
            values,
            group,
        });
    }
    Ok(out)
}

/// Every run of the sweep, in table order.
pub fn expand(axes: &[Axis]) -> Result<Vec<Case>, String> {
    // Groups in order of first appearance, each a list of axis indices of equal length.
    let mut groups: Vec<(String, Vec<usize>)> = Vec::new();
    for (i, a) in axes.iter().enumerate() {
        match groups.iter_mut().find(|(g, _)| *g == a.group) {
            Some((_, members)) => members.push(i),
            None => groups.push((a.group.clone(), vec![i])),
        }
    }
    let mut sizes = Vec::new();
    for (g, members) in &groups {
        let n = axes[members[0]].values.len();
        if let Some(&m) = members.iter().find(|&&m| axes[m].values.len() != n) {
            return Err(format!(
                "group '{g}': zipped axes need equal lengths, but '{}' has {n} values and '{}' {}",
                axes[members[0]].name,
                axes[m].name,
                axes[m].values.len()
            ));
        }
        sizes.push(n);
    }
    let total = sizes
        .iter()
        .try_fold(1usize, |acc, &n| {
            acc.checked_mul(n).filter(|t| *t <= MAX_CASES)
        })
        .ok_or_else(|| {
            format!(
                "the axes expand to more than the limit of {MAX_CASES} runs per sweep ({})",
                sizes
                    .iter()
                    .map(|s| s.to_string())
                    .collect::<Vec<_>>()
                    .join(" x ")
            )
        })?;
    let mut cases = Vec::with_capacity(total);
    for index in 0..total {
        let mut values = vec![toml::Value::Boolean(false); axes.len()];
        let mut rest = index;
        for ((_, members), &n) in groups.iter().zip(&sizes).rev() {
            let k = rest % n;
            rest /= n;
            for &m in members {
                values[m] = axes[m].values[k].clone();
            }
        }
        let key = CaseKey::of(axes.iter().map(|a| a.name.as_str()).zip(&values));
        cases.push(Case { index, values, key });
    }
    Ok(cases)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn axis_specs(text: &str) -> Vec<AxisSpec> {
        #[derive(serde::Deserialize)]
        struct F {
            axis: Vec<AxisSpec>,
        }
        toml::from_str::<F>(text).unwrap().axis
    }

    #[test]
    fn grid_of_groups_with_zipped_axes() {
        let a = axes(&axis_specs(
            r#"
            [[axis]]
            parameter = "p.m"
            values = [1, 2]
            [[axis]]
            name = "v"
            scenario = "phase.1.speed"
            group = "g"
            values = [0.3, 0.5, 0.7]
            [[axis]]
            parameter = ["a.x", "b.x"]
            group = "g"
            linspace = { start = 0.0, stop = 1.0, num = 3 }
            "#,
        ))
        .unwrap();
        let cases = expand(&a).unwrap();
        assert_eq!(cases.len(), 6);
        assert_eq!(
            cases[0].key.as_str(),
            r#"[["a.x",0.0],["p.m",1],["v",0.3]]"#
        );
        assert_eq!(
            cases[2].key.as_str(),
            r#"[["a.x",1.0],["p.m",1],["v",0.7]]"#
        );
        assert_eq!(
            cases[3].key.as_str(),
            r#"[["a.x",0.0],["p.m",2],["v",0.3]]"#
        );
        assert_eq!(
            a[2].target,
            Target::Parameters(vec!["a.x".into(), "b.x".into()])
        );
    }

    #[test]
    fn values_holding_separators_give_distinct_keys() {
        // `name=value;...` keys made x = "a;y=b", y = "c" and x = "a", y = "b;y=c" one case.
        let a = axes(&axis_specs(
            r#"
            [[axis]]
            name = "x"
            values = ["a;y=b", "a"]
            [[axis]]
            name = "y"
            values = ["c", "b;y=c"]
            "#,
        ))
        .unwrap();
        let cases = expand(&a).unwrap();
        let keys: std::collections::HashSet<&str> = cases.iter().map(|c| c.key.as_str()).collect();
        assert_eq!(keys.len(), 4, "{keys:?}");
    }

    #[test]
    fn ranges_include_the_stop_and_random_is_seeded() {
        let a = axes(&axis_specs(
            r#"
            [[axis]]
            parameter = "p.m"
            range = { start = 0.1, stop = 0.5, step = 0.1 }
            [[axis]]
            parameter = "p.k"
            random = { min = 2.0, max = 3.0, samples = 4, seed = 7 }
            "#,
        ))
        .unwrap();
        assert_eq!(a[0].values.len(), 5);
        let again = axes(&axis_specs(
            r#"
            [[axis]]
            parameter = "p.k"
            random = { min = 2.0, max = 3.0, samples = 4, seed = 7 }
            "#,
        ))
        .unwrap();
        assert_eq!(a[1].values, again[0].values);
        assert!(
            a[1].values
                .iter()
                .all(|v| (2.0..3.0).contains(&v.as_float().unwrap()))
        );
        let other = axes(&axis_specs(
            r#"
            [[axis]]
            parameter = "p.k"
            random = { min = 2.0, max = 3.0, samples = 4, seed = 8 }
            "#,
        ))
        .unwrap();
        assert_ne!(a[1].values, other[0].values);
    }

    #[test]
    fn bad_axes_are_named() {
        let label = axes(&axis_specs("[[axis]]\nname = \"n\"\nvalues = [5, 20]\n")).unwrap();
        assert_eq!(label[0].target, Target::Label);
        let err = axes(&axis_specs("[[axis]]\nvalues = [5, 20]\n")).unwrap_err();
        assert!(err.contains("a name for a label-only axis"), "{err}");
        let err = axes(&axis_specs("[[axis]]\nparameter = \"p.m\"\n")).unwrap_err();
        assert!(
            err.contains("axis 'p.m': give exactly one of values"),
            "{err}"
        );
        let err = axes(&axis_specs(
            "[[axis]]\nparameter = \"p.m\"\nrange = { start = 0.0, stop = 1e9, step = 1e-3 }\n",
        ))
        .unwrap_err();
        assert!(err.contains("limit of 100000"), "{err}");
        let a = axes(&axis_specs(
            "[[axis]]\nparameter = \"p.m\"\ngroup = \"g\"\nvalues = [1, 2]\n[[axis]]\nparameter = \"p.k\"\ngroup = \"g\"\nvalues = [1]\n",
        ))
        .unwrap();
        let err = expand(&a).unwrap_err();
        assert!(err.contains("zipped axes need equal lengths"), "{err}");
        let big = "[[axis]]\nparameter = \"p.a\"\nlinspace = { start = 0.0, stop = 1.0, num = 1000 }\n[[axis]]\nparameter = \"p.b\"\nlinspace = { start = 0.0, stop = 1.0, num = 1000 }\n";
        let err = expand(&axes(&axis_specs(big)).unwrap()).unwrap_err();
        assert!(err.contains("1000 x 1000"), "{err}");
    }
}
