//! Small helpers over `roxmltree`: child lookup, numbers with located errors, and OpenSim
//! component paths (`/jointset/knee_r/knee_angle_r`).

use std::path::{Path, PathBuf};

use roxmltree::{Document, Node};

use crate::error::{OsimError, Result};

/// Parses XML text (DTDs allowed, as OpenSim's files may carry one); a syntax error names
/// `path`, line and column.
pub(crate) fn parse_document<'input>(text: &'input str, path: &Path) -> Result<Document<'input>> {
    let options = roxmltree::ParsingOptions {
        allow_dtd: true,
        ..roxmltree::ParsingOptions::default()
    };
    Document::parse_with_options(text, options).map_err(|e| {
        let pos = e.pos();
        OsimError::Xml {
            path: path.to_path_buf(),
            line: pos.row,
            column: pos.col,
            message: e.to_string(),
        }
    })
}

/// A parsed document and the file it came from, to locate errors.
pub(crate) struct Source<'a, 'input> {
    pub doc: &'a Document<'input>,
    pub path: PathBuf,
}

impl<'a, 'input> Source<'a, 'input> {
    pub fn new(doc: &'a Document<'input>, path: &Path) -> Self {
        Source {
            doc,
            path: path.to_path_buf(),
        }
    }

    /// An error located at `node`.
    pub fn error(&self, node: Node<'_, '_>, message: impl Into<String>) -> OsimError {
        let pos = self.doc.text_pos_at(node.range().start);
        OsimError::Model {
            path: self.path.clone(),
            line: pos.row,
            column: pos.col,
            message: message.into(),
        }
    }

    /// The finite numbers of `node`'s text, separated by whitespace; `what` names the field.
    pub fn numbers(&self, node: Node<'_, '_>, what: &str) -> Result<Vec<f64>> {
        node.text()
            .unwrap_or("")
            .split_whitespace()
            .map(|word| match word.parse::<f64>() {
                Ok(v) if v.is_finite() => Ok(v),
                _ => Err(self.error(
                    node,
                    format!(
                        "{what}: <{}> holds '{word}', not a finite number",
                        tag(node)
                    ),
                )),
            })
            .collect()
    }

    /// Exactly `N` numbers.
    pub fn fixed<const N: usize>(&self, node: Node<'_, '_>, what: &str) -> Result<[f64; N]> {
        let values = self.numbers(node, what)?;
        values.as_slice().try_into().map_err(|_| {
            self.error(
                node,
                format!(
                    "{what}: <{}> must hold {N} numbers, found {}",
                    tag(node),
                    values.len()
                ),
            )
        })
    }

    /// `N` numbers from the child `name` of `parent`, or `default` when it is absent.
    pub fn fixed_child<const N: usize>(
        &self,
        parent: Node<'_, '_>,
        name: &str,
        what: &str,
        default: [f64; N],
    ) -> Result<[f64; N]> {
        match child(parent, name) {
            Some(node) => self.fixed(node, what),
            None => Ok(default),
        }
    }

    /// A number from the child `name` of `parent`, or `default` when it is absent.
    pub fn number_child(
        &self,
        parent: Node<'_, '_>,
        name: &str,
        what: &str,
        default: f64,
    ) -> Result<f64> {
        Ok(self.fixed_child::<1>(parent, name, what, [default])?[0])
    }

    /// A boolean from the child `name` (`true`/`false`, `1`/`0`), or `default`.
    pub fn bool_child(
        &self,
        parent: Node<'_, '_>,
        name: &str,
        what: &str,
        default: bool,
    ) -> Result<bool> {
        let Some(node) = child(parent, name) else {
            return Ok(default);
        };
        match node.text().unwrap_or("").trim() {
            "true" | "True" | "TRUE" | "1" => Ok(true),
            "false" | "False" | "FALSE" | "0" => Ok(false),
            other => Err(self.error(
                node,
                format!("{what}: <{name}> must be true or false, found '{other}'"),
            )),
        }
    }
}

/// The tag name of an element.
pub(crate) fn tag<'a>(node: Node<'a, '_>) -> &'a str {
    node.tag_name().name()
}

/// The first child element called `name`.
pub(crate) fn child<'a, 'input>(node: Node<'a, 'input>, name: &str) -> Option<Node<'a, 'input>> {
    node.children()
        .find(|c| c.is_element() && c.tag_name().name() == name)
}

/// Every child element.
pub(crate) fn elements<'a, 'input>(
    node: Node<'a, 'input>,
) -> impl Iterator<Item = Node<'a, 'input>> {
    node.children().filter(|c| c.is_element())
}

/// The elements of an OpenSim set: the children of `<objects>` when there is one (OpenSim
/// `Set`s), else the children themselves (OpenSim 4 list properties such as `<frames>`).
pub(crate) fn set_members<'a, 'input>(node: Node<'a, 'input>) -> Vec<Node<'a, 'input>> {
    match child(node, "objects") {
        Some(objects) => elements(objects).collect(),
        None => elements(node).collect(),
    }
}

/// The trimmed text of the child `name`, when present and not empty.
pub(crate) fn child_text<'a>(node: Node<'a, '_>, name: &str) -> Option<&'a str> {
    child(node, name)
        .and_then(|c| c.text())
        .map(str::trim)
        .filter(|t| !t.is_empty())
}

/// The `name` attribute of an element (empty when absent).
pub(crate) fn name_of<'a>(node: Node<'a, '_>) -> &'a str {
    node.attribute("name").unwrap_or("")
}

/// The OpenSim component path of an element: the names of its named ancestors below the
/// `<Model>` element, e.g. `/jointset/knee_r/knee_angle_r`.
pub(crate) fn component_path(node: Node<'_, '_>) -> String {
    let mut names: Vec<&str> = node
        .ancestors()
        .filter(|n| n.is_element())
        .take_while(|n| tag(*n) != "Model")
        .filter_map(|n| n.attribute("name"))
        .collect();
    names.reverse();
    let mut path = String::new();
    for name in names {
        path.push('/');
        path.push_str(name);
    }
    path
}

/// Resolves an OpenSim socket path (`/bodyset/femur_r`, `femur_r_offset`, `../femur_r`)
/// relative to the path of the component that owns the socket.
pub(crate) fn resolve_path(owner: &str, target: &str) -> String {
    let mut parts: Vec<&str> = if target.starts_with('/') {
        Vec::new()
    } else {
        owner.split('/').filter(|p| !p.is_empty()).collect()
    };
    for part in target.split('/') {
        match part {
            "" | "." => {}
            ".." => {
                parts.pop();
            }
            other => parts.push(other),
        }
    }
    let mut path = String::new();
    for part in parts {
        path.push('/');
        path.push_str(part);
    }
    path
}

/// The last segment of a path (`/bodyset/femur_r` → `femur_r`).
pub(crate) fn last_segment(path: &str) -> &str {
    path.rsplit('/').next().unwrap_or(path)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn paths_resolve_like_opensim_sockets() {
        assert_eq!(
            resolve_path("/jointset/hip_r", "pelvis_offset"),
            "/jointset/hip_r/pelvis_offset"
        );
        assert_eq!(
            resolve_path("/jointset/hip_r", "/bodyset/pelvis"),
            "/bodyset/pelvis"
        );
        assert_eq!(
            resolve_path("/jointset/hip_r", "../../bodyset/pelvis"),
            "/bodyset/pelvis"
        );
        assert_eq!(resolve_path("/a/b", "./c"), "/a/b/c");
        assert_eq!(last_segment("/bodyset/femur_r"), "femur_r");
        assert_eq!(last_segment("femur_r"), "femur_r");
    }

    #[test]
    fn component_paths_and_numbers() {
        let text = "<OpenSimDocument><Model name=\"m\"><JointSet name=\"jointset\"><objects>\
                    <PinJoint name=\"j\"><coordinates><Coordinate name=\"q\">\
                    <range>-1 x</range></Coordinate></coordinates></PinJoint></objects>\
                    </JointSet></Model></OpenSimDocument>";
        let doc = Document::parse(text).unwrap();
        let src = Source::new(&doc, Path::new("m.osim"));
        let coordinate = doc
            .descendants()
            .find(|n| n.has_tag_name("Coordinate"))
            .unwrap();
        assert_eq!(component_path(coordinate), "/jointset/j/q");
        let range = child(coordinate, "range").unwrap();
        let err = src
            .fixed::<2>(range, "coordinate 'q'")
            .unwrap_err()
            .to_string();
        assert!(err.starts_with("m.osim:1:"), "{err}");
        assert!(
            err.contains("coordinate 'q'") && err.contains("'x'"),
            "{err}"
        );
    }
}
