//! Small roxmltree helpers shared by the SSD, SSV and modelDescription readers.

use crate::error::{Location, Problem};
use roxmltree::{Document, Node};
use std::path::Path;

pub const SSD_NS: &str = "http://ssp-standard.org/SSP1/SystemStructureDescription";
pub const SSC_NS: &str = "http://ssp-standard.org/SSP1/SystemStructureCommon";
pub const SSV_NS: &str = "http://ssp-standard.org/SSP1/SystemStructureParameterValues";
pub const SSM_NS: &str = "http://ssp-standard.org/SSP1/SystemStructureParameterMapping";

/// Parses XML text, turning a syntax error into a problem with the file and line.
pub fn parse_document<'a>(text: &'a str, file: &Path) -> Result<Document<'a>, Problem> {
    let options = roxmltree::ParsingOptions {
        allow_dtd: false,
        ..Default::default()
    };
    Document::parse_with_options(text, options).map_err(|e| {
        let pos = e.pos();
        Problem::at(
            Location::at(file, pos.row),
            format!("malformed XML (column {}): {e}", pos.col),
        )
    })
}

/// 1-based line of a node.
pub fn line_of(node: Node) -> u32 {
    node.document().text_pos_at(node.range().start).row
}

pub fn location_of(node: Node, file: &Path) -> Location {
    Location::at(file, line_of(node))
}

/// Whether `node` is the element `name` in namespace `ns`.
pub fn is(node: Node, ns: &str, name: &str) -> bool {
    node.is_element() && node.tag_name().name() == name && node.tag_name().namespace() == Some(ns)
}

/// Element children in namespace `ns` with local name `name`.
pub fn children<'a, 'input: 'a>(
    node: Node<'a, 'input>,
    ns: &'a str,
    name: &'a str,
) -> impl Iterator<Item = Node<'a, 'input>> + 'a {
    node.children().filter(move |c| is(*c, ns, name))
}

pub fn child<'a, 'input: 'a>(
    node: Node<'a, 'input>,
    ns: &'a str,
    name: &'a str,
) -> Option<Node<'a, 'input>> {
    children(node, ns, name).next()
}

/// A required attribute, or a problem naming the element and attribute.
pub fn required_attr<'a>(node: Node<'a, '_>, name: &str, file: &Path) -> Result<&'a str, Problem> {
    node.attribute(name).ok_or_else(|| {
        Problem::at(
            location_of(node, file),
            format!(
                "<{}> lacks the required attribute '{name}'",
                node.tag_name().name()
            ),
        )
    })
}

/// An optional xs:double attribute.
pub fn double_attr(node: Node, name: &str, file: &Path) -> Result<Option<f64>, Problem> {
    match node.attribute(name) {
        None => Ok(None),
        Some(text) => crate::value::parse_xs_double(text)
            .map(Some)
            .ok_or_else(|| {
                Problem::at(
                    location_of(node, file),
                    format!(
                        "<{}> {name}=\"{text}\" is not a number",
                        node.tag_name().name()
                    ),
                )
            }),
    }
}
