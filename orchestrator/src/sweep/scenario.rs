//! Editing fields of the MainController's scenario (a TOML document) for `scenario` axes. The
//! edited document is passed to the run as the scenario parameter's new value (TOML text).

use std::path::Path;

/// Largest scenario file read (bytes).
pub const MAX_SCENARIO_FILE_BYTES: u64 = 16 << 20;

/// The scenario text a parameter value stands for: the value itself when it is a TOML document
/// (it holds a line break or a `key = value`), else a file: a `file:` URI or an absolute path,
/// or a path relative to the system's folder.
pub fn scenario_text(value: &str, system_dir: &Path) -> Result<String, String> {
    if value.contains('\n') || value.contains('=') {
        return Ok(value.to_owned());
    }
    if value.trim().is_empty() {
        return Err("the scenario parameter is empty".into());
    }
    let path = if let Some(rest) = value.strip_prefix("file://") {
        std::path::PathBuf::from(rest)
    } else if let Some(rest) = value.strip_prefix("file:") {
        std::path::PathBuf::from(rest)
    } else if Path::new(value).is_absolute() {
        std::path::PathBuf::from(value)
    } else {
        system_dir.join(value)
    };
    crate::files::read_regular_file(&path, MAX_SCENARIO_FILE_BYTES, "MAX_SCENARIO_FILE_BYTES")
        .map_err(|e| format!("scenario file {}: {e}", path.display()))
}

/// Sets `field` (dotted keys; array elements by 1-based index, e.g. `phase.2.speed`) to `value`.
/// Tables along the path and array elements must exist; the last key may be new (the
/// MainController refuses keys it does not know, so a misspelling still fails loudly).
fn set_in(
    node: &mut toml::Value,
    parts: &[&str],
    depth: usize,
    field: &str,
    value: toml::Value,
) -> Result<(), String> {
    let part = parts[depth];
    let last = depth + 1 == parts.len();
    let place = if depth == 0 {
        "the scenario".to_string()
    } else {
        format!("'{}'", parts[..depth].join("."))
    };
    let next = match node {
        toml::Value::Table(t) => {
            if last {
                t.insert(part.to_owned(), value);
                return Ok(());
            }
            t.get_mut(part)
                .ok_or_else(|| format!("scenario field '{field}': {place} has no key '{part}'"))?
        }
        toml::Value::Array(a) => {
            let index: usize = part.parse().map_err(|_| {
                format!("scenario field '{field}': {place} is a list; '{part}' is no 1-based index")
            })?;
            if index == 0 || index > a.len() {
                return Err(format!(
                    "scenario field '{field}': {place} has {} entries, no entry {index}",
                    a.len()
                ));
            }
            if last {
                a[index - 1] = value;
                return Ok(());
            }
            &mut a[index - 1]
        }
        _ => {
            return Err(format!(
                "scenario field '{field}': {place} is a value, not a table or list"
            ));
        }
    };
    set_in(next, parts, depth + 1, field, value)
}

/// The scenario document with every (field, value) applied, as TOML text.
pub fn edited(text: &str, edits: &[(String, toml::Value)]) -> Result<String, String> {
    let doc: toml::Table = toml::from_str(text)
        .map_err(|e| format!("the base scenario: {}", e.to_string().trim_end()))?;
    let mut root = toml::Value::Table(doc);
    for (field, value) in edits {
        let parts: Vec<&str> = field.split('.').collect();
        if parts.iter().any(|p| p.is_empty()) {
            return Err(format!("scenario field '{field}': empty part"));
        }
        set_in(&mut root, &parts, 0, field, value.clone())?;
    }
    toml::to_string(&root).map_err(|e| format!("writing the edited scenario: {e}"))
}

#[cfg(test)]
mod tests {
    use super::*;

    const BASE: &str =
        "spacing = 0.03\n[[phase]]\nname = \"a\"\nspeed = 0.5\n[[phase]]\nname = \"b\"\n";

    #[test]
    fn edits_keys_and_list_entries() {
        let out = edited(
            BASE,
            &[
                ("spacing".into(), toml::Value::Float(0.01)),
                ("phase.2.speed".into(), toml::Value::Float(0.3)),
            ],
        )
        .unwrap();
        let doc: toml::Table = toml::from_str(&out).unwrap();
        assert_eq!(doc["spacing"].as_float(), Some(0.01));
        assert_eq!(doc["phase"][1]["speed"].as_float(), Some(0.3));
        assert_eq!(doc["phase"][0]["speed"].as_float(), Some(0.5));
    }

    #[test]
    fn missing_places_are_named() {
        let err = edited(BASE, &[("phase.3.speed".into(), toml::Value::Float(1.0))]).unwrap_err();
        assert!(err.contains("has 2 entries, no entry 3"), "{err}");
        let err = edited(BASE, &[("phases.1.speed".into(), toml::Value::Float(1.0))]).unwrap_err();
        assert!(err.contains("has no key 'phases'"), "{err}");
        let err = edited(BASE, &[("spacing.x".into(), toml::Value::Float(1.0))]).unwrap_err();
        assert!(err.contains("is a value"), "{err}");
    }
}
