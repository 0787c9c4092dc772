//! The flat form of an example's SSD for tools without system-level parameters.
//!
//! An example writes each robot's description, base pose and tool offset and the scene once, as
//! parameter connectors of the system bound in a system-level `.ssv` and connected to every
//! component parameter that needs them (SSP 1.0's system parameters; our orchestrator and
//! OMSimulator read them). libcosim refuses system-level connectors and ignores system-level
//! bindings, and fmpy.ssp reads only component bindings; for them this writes the same system
//! with each connected component parameter bound on its component to the system parameter's
//! value: the system connectors, their binding and their connections removed, nothing else
//! changed. Generated from the single source at pack time, never committed.

use std::collections::{BTreeMap, HashMap, HashSet};
use std::path::Path;

use anyhow::{Context as _, Result, bail};
use roxmltree::{Document, Node};

const SSD_NS: &str = "http://ssp-standard.org/SSP1/SystemStructureDescription";
const SSV_NS: &str = "http://ssp-standard.org/SSP1/SystemStructureParameterValues";

/// The flattened SSD, the component `.ssv` files with the system values added (archive name
/// -> text) and the `.ssv` files it no longer references.
pub struct Flat {
    pub ssd: String,
    pub ssvs: BTreeMap<String, String>,
    /// `source`s of the removed system-level bindings (archive-relative).
    pub dropped_sources: Vec<String>,
}

fn is(node: Node, ns: &str, name: &str) -> bool {
    node.is_element() && node.tag_name().namespace() == Some(ns) && node.tag_name().name() == name
}

fn child<'a, 'i>(node: Node<'a, 'i>, ns: &str, name: &str) -> Option<Node<'a, 'i>> {
    node.children().find(|c| is(*c, ns, name))
}

/// The byte range of `node` with the indentation before it and its line break, so removing it
/// leaves no blank line.
fn whole_lines(text: &str, node: Node) -> std::ops::Range<usize> {
    let r = node.range();
    let start = text[..r.start]
        .rfind('\n')
        .map(|i| i + 1)
        .filter(|&i| text[i..r.start].trim().is_empty())
        .unwrap_or(r.start);
    let end = if text[r.end..].starts_with('\n') {
        r.end + 1
    } else {
        r.end
    };
    start..end
}

/// `(parameter name, the XML of its value element)` of every `ssv:Parameter` in `set`.
fn parameter_values(set: Node, text: &str) -> Vec<(String, String)> {
    set.descendants()
        .filter(|n| is(*n, SSV_NS, "Parameter"))
        .filter_map(|p| {
            let name = p.attribute("name")?.to_string();
            let value = p.children().find(|c| c.is_element())?;
            Some((name, text[value.range()].to_string()))
        })
        .collect()
}

/// The flat SSD of the example folder `folder`, or `None` when its system has no parameter
/// connectors (it is flat already).
pub fn flatten(folder: &Path, ssd_text: &str) -> Result<Option<Flat>> {
    let doc = Document::parse(ssd_text).context("SystemStructure.ssd: not well-formed XML")?;
    let line = |n: Node| doc.text_pos_at(n.range().start).row;
    let root = doc.root_element();
    let system = child(root, SSD_NS, "System").context("SystemStructure.ssd: no ssd:System")?;
    let Some(connectors) = child(system, SSD_NS, "Connectors") else {
        return Ok(None);
    };
    let parameters: HashSet<&str> = connectors
        .children()
        .filter(|c| is(*c, SSD_NS, "Connector"))
        .filter_map(|c| c.attribute("name"))
        .collect();
    if parameters.is_empty() {
        return Ok(None);
    }
    let mut removed: Vec<std::ops::Range<usize>> = vec![whole_lines(ssd_text, connectors)];
    let mut inserted: Vec<(usize, String)> = Vec::new();
    let mut dropped_sources = Vec::new();

    // The system parameters' values, from the system's bindings (inline or .ssv files).
    let mut values: HashMap<String, String> = HashMap::new();
    if let Some(bindings) = child(system, SSD_NS, "ParameterBindings") {
        removed.push(whole_lines(ssd_text, bindings));
        for b in bindings
            .children()
            .filter(|c| is(*c, SSD_NS, "ParameterBinding"))
        {
            let mut found = Vec::new();
            if let Some(source) = b.attribute("source") {
                let path = folder.join(source);
                let ssv = std::fs::read_to_string(&path)
                    .with_context(|| format!("reading {}", path.display()))?;
                let ssv_doc = Document::parse(&ssv)
                    .with_context(|| format!("{}: not well-formed XML", path.display()))?;
                found.extend(parameter_values(ssv_doc.root_element(), &ssv));
                dropped_sources.push(source.to_string());
            }
            found.extend(parameter_values(b, ssd_text));
            for (name, value) in found {
                if !parameters.contains(name.as_str()) {
                    bail!(
                        "SystemStructure.ssd:{}: the system-level binding of '{name}' names no system parameter: a flat SSD cannot keep it (libcosim ignores system-level bindings)",
                        line(b)
                    );
                }
                values.insert(name, value);
            }
        }
    }

    // Each component's connected parameters, with the value each gets.
    let mut per_component: BTreeMap<String, Vec<(String, String)>> = BTreeMap::new();
    let connections = child(system, SSD_NS, "Connections");
    for c in connections
        .iter()
        .flat_map(|cs| cs.children())
        .filter(|c| is(*c, SSD_NS, "Connection") && c.attribute("startElement").is_none())
    {
        removed.push(whole_lines(ssd_text, c));
        let (Some(parameter), Some(element), Some(connector)) = (
            c.attribute("startConnector"),
            c.attribute("endElement"),
            c.attribute("endConnector"),
        ) else {
            bail!(
                "SystemStructure.ssd:{}: a connection from the system boundary needs startConnector, endElement and endConnector",
                line(c)
            );
        };
        // An unbound system parameter: the component keeps its own value.
        if let Some(value) = values.get(parameter) {
            per_component
                .entry(element.to_string())
                .or_default()
                .push((connector.to_string(), value.clone()));
        }
    }

    // The values bound on their components: added to the component's own .ssv when it has one
    // (libcosim applies one ParameterBinding per component, the first), else in a
    // ParameterBinding of their own, inline.
    let mut ssvs = BTreeMap::new();
    let elements =
        child(system, SSD_NS, "Elements").context("SystemStructure.ssd: no ssd:Elements")?;
    for component in elements.children().filter(|c| is(*c, SSD_NS, "Component")) {
        let name = component.attribute("name").unwrap_or("");
        let Some(params) = per_component.remove(name) else {
            continue;
        };
        let lines: String = params
            .iter()
            .map(|(variable, value)| {
                format!("    <ssv:Parameter name=\"{variable}\">{value}</ssv:Parameter>\n")
            })
            .collect();
        let own_ssv = child(component, SSD_NS, "ParameterBindings")
            .and_then(|b| b.children().find(|c| is(*c, SSD_NS, "ParameterBinding")))
            .filter(|b| b.attribute("prefix").is_none())
            .and_then(|b| b.attribute("source"));
        if let Some(source) = own_ssv {
            let path = folder.join(source);
            let text = std::fs::read_to_string(&path)
                .with_context(|| format!("reading {}", path.display()))?;
            let close = "</ssv:Parameters>";
            let at = text.rfind(close).with_context(|| {
                format!(
                    "{}: no </ssv:Parameters> to add the system values before",
                    path.display()
                )
            })?;
            let line_start = text[..at].rfind('\n').map_or(at, |i| i + 1);
            let mut out = text.clone();
            out.insert_str(line_start, &lines);
            ssvs.insert(source.trim_start_matches("./").to_string(), out);
            continue;
        }
        let mut xml =
            String::from("          <ssd:ParameterBinding>\n            <ssd:ParameterValues>\n");
        xml.push_str(&format!(
            "              <ssv:ParameterSet xmlns:ssv=\"{SSV_NS}\" version=\"1.0\" name=\"system parameters\">\n                <ssv:Parameters>\n"
        ));
        for (variable, value) in params {
            xml.push_str(&format!(
                "                  <ssv:Parameter name=\"{variable}\">{value}</ssv:Parameter>\n"
            ));
        }
        xml.push_str("                </ssv:Parameters>\n              </ssv:ParameterSet>\n            </ssd:ParameterValues>\n          </ssd:ParameterBinding>\n");
        match child(component, SSD_NS, "ParameterBindings") {
            Some(existing) => {
                // Before the closing tag's line.
                let end = existing.range().end - "</ssd:ParameterBindings>".len();
                let at = ssd_text[..end].rfind('\n').map_or(end, |i| i + 1);
                inserted.push((at, xml));
            }
            None => {
                // After the connectors (SSP 1.0's order: Connectors, ElementGeometry,
                // ParameterBindings, Annotations).
                let after = child(component, SSD_NS, "ElementGeometry")
                    .or_else(|| child(component, SSD_NS, "Connectors"))
                    .context("a component with connected parameters has connectors")?;
                let at = whole_lines(ssd_text, after).end;
                inserted.push((
                    at,
                    format!(
                        "        <ssd:ParameterBindings>\n{xml}        </ssd:ParameterBindings>\n"
                    ),
                ));
            }
        }
    }
    if let Some((name, _)) = per_component.into_iter().next() {
        bail!(
            "SystemStructure.ssd: a system parameter is connected to '{name}', which is not a component"
        );
    }

    // Apply the edits from the end, so earlier offsets stay valid.
    let mut edits: Vec<(usize, usize, String)> = removed
        .into_iter()
        .map(|r| (r.start, r.end, String::new()))
        .chain(inserted.into_iter().map(|(at, text)| (at, at, text)))
        .collect();
    edits.sort_by(|a, b| b.0.cmp(&a.0).then(b.1.cmp(&a.1)));
    let mut out = ssd_text.to_string();
    for (start, end, text) in edits {
        out.replace_range(start..end, &text);
    }
    let note = "<!-- Flat form written by `cargo xtask ssp` for tools without system-level parameters (libcosim, fmpy.ssp): each system parameter's value bound on the components it was connected to. Edit the example, not this file. -->\n";
    let at = if out.starts_with("<?xml") {
        out.find('\n').map_or(0, |i| i + 1)
    } else {
        0
    };
    out.insert_str(at, note);
    Ok(Some(Flat {
        ssd: out,
        ssvs,
        dropped_sources,
    }))
}

#[cfg(test)]
mod tests {
    use super::*;

    const SSD: &str = r#"<?xml version="1.0" encoding="UTF-8"?>
<ssd:SystemStructureDescription xmlns:ssd="http://ssp-standard.org/SSP1/SystemStructureDescription" xmlns:ssc="http://ssp-standard.org/SSP1/SystemStructureCommon" xmlns:ssv="http://ssp-standard.org/SSP1/SystemStructureParameterValues" version="1.0" name="s">
  <ssd:System name="s">
    <ssd:Connectors>
      <ssd:Connector name="base_y" kind="parameter"><ssc:Real unit="m"/></ssd:Connector>
      <ssd:Connector name="unbound" kind="parameter"><ssc:Real/></ssd:Connector>
    </ssd:Connectors>
    <ssd:ParameterBindings>
      <ssd:ParameterBinding source="system.ssv"/>
    </ssd:ParameterBindings>
    <ssd:Elements>
      <ssd:Component name="a" source="resources/A.fmu">
        <ssd:Connectors>
          <ssd:Connector name="y" kind="parameter"><ssc:Real/></ssd:Connector>
        </ssd:Connectors>
        <ssd:ParameterBindings>
          <ssd:ParameterBinding source="a.ssv"/>
        </ssd:ParameterBindings>
      </ssd:Component>
      <ssd:Component name="b" source="resources/B.fmu">
        <ssd:Connectors>
          <ssd:Connector name="base[2]" kind="parameter"><ssc:Real/></ssd:Connector>
        </ssd:Connectors>
      </ssd:Component>
    </ssd:Elements>
    <ssd:Connections>
      <ssd:Connection startElement="a" startConnector="out" endElement="b" endConnector="in"/>
      <ssd:Connection startConnector="base_y" endElement="a" endConnector="y"/>
      <ssd:Connection startConnector="base_y" endElement="b" endConnector="base[2]"/>
      <ssd:Connection startConnector="unbound" endElement="b" endConnector="base[2]"/>
    </ssd:Connections>
  </ssd:System>
</ssd:SystemStructureDescription>
"#;

    #[test]
    fn system_parameters_become_component_bindings_and_nothing_else_changes() {
        let dir = tempfile::tempdir().unwrap();
        std::fs::write(
            dir.path().join("a.ssv"),
            "<ssv:ParameterSet xmlns:ssv=\"http://ssp-standard.org/SSP1/SystemStructureParameterValues\" version=\"1.0\" name=\"a\">\n  <ssv:Parameters>\n    <ssv:Parameter name=\"k\"><ssv:Real value=\"2\"/></ssv:Parameter>\n  </ssv:Parameters>\n</ssv:ParameterSet>\n",
        )
        .unwrap();
        std::fs::write(
            dir.path().join("system.ssv"),
            r#"<ssv:ParameterSet xmlns:ssv="http://ssp-standard.org/SSP1/SystemStructureParameterValues" version="1.0" name="system"><ssv:Parameters>
<ssv:Parameter name="base_y"><ssv:Real value="0.8"/></ssv:Parameter></ssv:Parameters></ssv:ParameterSet>"#,
        )
        .unwrap();
        let flat = flatten(dir.path(), SSD).unwrap().unwrap();
        assert_eq!(flat.dropped_sources, vec!["system.ssv".to_string()]);
        let doc = Document::parse(&flat.ssd).unwrap();
        let system = child(doc.root_element(), SSD_NS, "System").unwrap();
        assert!(child(system, SSD_NS, "Connectors").is_none());
        assert!(child(system, SSD_NS, "ParameterBindings").is_none());
        let connections: Vec<_> = doc
            .descendants()
            .filter(|n| is(*n, SSD_NS, "Connection"))
            .collect();
        assert_eq!(connections.len(), 1, "the component connection stays");
        let bound = |component: &str| -> Vec<(String, String)> {
            let c = doc
                .descendants()
                .find(|n| is(*n, SSD_NS, "Component") && n.attribute("name") == Some(component))
                .unwrap();
            parameter_values(c, &flat.ssd)
        };
        // a has its own .ssv: the value is added there (libcosim applies one binding each).
        assert!(bound("a").is_empty());
        let a_ssv = &flat.ssvs["a.ssv"];
        let a_doc = Document::parse(a_ssv).unwrap();
        assert_eq!(
            parameter_values(a_doc.root_element(), a_ssv),
            vec![
                ("k".to_string(), "<ssv:Real value=\"2\"/>".to_string()),
                ("y".to_string(), "<ssv:Real value=\"0.8\"/>".to_string())
            ]
        );
        assert_eq!(
            bound("b"),
            vec![("base[2]".into(), "<ssv:Real value=\"0.8\"/>".into())]
        );
        let a = doc
            .descendants()
            .find(|n| is(*n, SSD_NS, "Component") && n.attribute("name") == Some("a"))
            .unwrap();
        let sources: Vec<_> = a
            .descendants()
            .filter(|n| is(*n, SSD_NS, "ParameterBinding"))
            .map(|n| n.attribute("source"))
            .collect();
        assert_eq!(sources, vec![Some("a.ssv")], "one binding: its own .ssv");
        assert!(
            !flat.ssd.contains("\n\n"),
            "no blank lines left:\n{}",
            flat.ssd
        );
    }

    #[test]
    fn a_flat_ssd_is_left_alone() {
        let dir = tempfile::tempdir().unwrap();
        let flat_already = SSD
            .replace(
                "    <ssd:Connectors>\n      <ssd:Connector name=\"base_y\" kind=\"parameter\"><ssc:Real unit=\"m\"/></ssd:Connector>\n      <ssd:Connector name=\"unbound\" kind=\"parameter\"><ssc:Real/></ssd:Connector>\n    </ssd:Connectors>\n",
                "",
            );
        assert!(flatten(dir.path(), &flat_already).unwrap().is_none());
    }
}
