//! Small roxmltree helpers shared by the SSD, SSV and modelDescription readers.

use crate::error::{Location, Problem};
use roxmltree::{Document, Node};
use std::cell::RefCell;
use std::path::Path;

/// Largest SSD or SSV file read (bytes): far above any real system description (the examples
/// are a few tens of kB), so `/dev/zero` or a huge file is refused instead of read forever.
pub const MAX_XML_FILE_BYTES: u64 = 64 << 20;

pub use crate::files::read_regular_file;

/// Byte offsets of the line starts of one document text, so a node's line is a binary search
/// (roxmltree's `text_pos_at` scans from the start: quadratic over a large file's problems).
struct LineIndex {
    /// Identifies the text: address, length and a sample of its bytes.
    key: (usize, usize, u64),
    starts: Vec<usize>,
}

/// Documents whose line index is kept (an SSD and the SSV files read while reading it).
const LINE_INDEX_CACHE: usize = 4;

thread_local! {
    static LINE_INDEXES: RefCell<Vec<LineIndex>> = const { RefCell::new(Vec::new()) };
}

fn text_key(text: &str) -> (usize, usize, u64) {
    // A sample of up to 64 bytes spread over the text, so a text freed and another of the same
    // length allocated at the same address is told apart.
    let bytes = text.as_bytes();
    let mut sample: u64 = 0xcbf2_9ce4_8422_2325;
    if !bytes.is_empty() {
        let stride = (bytes.len() / 64).max(1);
        for &b in bytes.iter().step_by(stride) {
            sample = (sample ^ u64::from(b)).wrapping_mul(0x100_0000_01b3);
        }
    }
    (text.as_ptr() as usize, text.len(), sample)
}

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

/// 1-based line of byte offset `pos` in `text` (a cached line index per document).
pub fn line_at(text: &str, pos: usize) -> u32 {
    let key = text_key(text);
    LINE_INDEXES.with(|cache| {
        let mut cache = cache.borrow_mut();
        let i = match cache.iter().position(|l| l.key == key) {
            Some(i) => i,
            None => {
                let mut starts = vec![0];
                starts.extend(text.match_indices('\n').map(|(i, _)| i + 1));
                if cache.len() == LINE_INDEX_CACHE {
                    cache.remove(0);
                }
                cache.push(LineIndex { key, starts });
                cache.len() - 1
            }
        };
        let line = cache[i].starts.partition_point(|&s| s <= pos);
        u32::try_from(line).unwrap_or(u32::MAX)
    })
}

/// 1-based line of a node.
pub fn line_of(node: Node) -> u32 {
    line_at(node.document().input_text(), node.range().start)
}

pub fn location_of(node: Node, file: &Path) -> Location {
    Location::at(file, line_of(node))
}

/// A readable name of an element: `prefix:name` as written, plus its namespace.
pub fn describe_element(node: Node) -> String {
    let name = node.tag_name().name();
    match node.tag_name().namespace() {
        None => format!("<{name}> (no namespace)"),
        Some(ns) => {
            let prefix = node.lookup_prefix(ns).filter(|p| !p.is_empty());
            match prefix {
                Some(p) => format!("<{p}:{name}> (namespace {ns})"),
                None => format!("<{name}> (namespace {ns})"),
            }
        }
    }
}

/// Problems for element children of `node` that are not one of `allowed` (namespace, local
/// name): SSP 1.0 allows foreign content only inside `ssc:Annotation`, so anything else, a
/// misspelled element or a wrong namespace URI included, would otherwise be lost silently.
pub fn unexpected_children(
    node: Node,
    allowed: &[(&str, &str)],
    file: &Path,
    problems: &mut Vec<Problem>,
) {
    for c in node.children().filter(|c| c.is_element()) {
        if allowed.iter().any(|&(ns, name)| is(c, ns, name)) {
            continue;
        }
        let expected: Vec<String> = allowed
            .iter()
            .map(|&(ns, name)| format!("{}:{name}", short_prefix(ns)))
            .collect();
        problems.push(Problem::at(
            location_of(c, file),
            format!(
                "unknown element {} in <{}>; expected {}",
                describe_element(c),
                node.tag_name().name(),
                if expected.is_empty() {
                    "no child elements".to_string()
                } else {
                    expected.join(", ")
                }
            ),
        ));
    }
}

/// Problems for attributes of `node` without a namespace that are neither in `allowed` nor the
/// `id` and `description` every SSP element has: the SSP 1.0 XSDs allow no others, and a
/// misspelled optional attribute (`suppresUnitConversion`, `prefx`) would otherwise be ignored.
/// Attributes in a namespace (`xsi:schemaLocation`, a tool's own) are left alone.
pub fn unexpected_attributes(
    node: Node,
    allowed: &[&str],
    file: &Path,
    problems: &mut Vec<Problem>,
) {
    for a in node.attributes() {
        if a.namespace().is_some() {
            continue;
        }
        let name = a.name();
        if allowed.contains(&name) || name == "id" || name == "description" {
            continue;
        }
        let mut expected: Vec<&str> = allowed.to_vec();
        expected.extend(["id", "description"]);
        problems.push(Problem::at(
            location_of(node, file),
            format!(
                "unknown attribute '{name}' on {}; expected {}",
                describe_element(node),
                expected.join(", ")
            ),
        ));
    }
}

fn short_prefix(ns: &str) -> &'static str {
    match ns {
        SSD_NS => "ssd",
        SSC_NS => "ssc",
        SSV_NS => "ssv",
        SSM_NS => "ssm",
        _ => "?",
    }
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
