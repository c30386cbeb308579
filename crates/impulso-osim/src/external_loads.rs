//! OpenSim `ExternalLoads` files (`grf_walk.xml`): which force of a ground-reaction file acts
//! on which body. Each `ExternalForce` names the body it is `applied_to_body` and the column
//! prefixes of its force, point and torque in the data file (`force_identifier`
//! `ground_force_r_v` → columns `ground_force_r_vx`, `…vy`, `…vz`).

use std::path::{Path, PathBuf};

use roxmltree::Node;

use crate::Model;
use crate::error::{OsimError, Result};
use crate::xml::{Source, child, child_text, elements, name_of, parse_document, tag};

/// One `ExternalForce`.
#[derive(Debug, Clone, PartialEq)]
pub struct ExternalForce {
    /// Its name (`Right_GRF`).
    pub name: String,
    /// `applied_to_body` (`calcn_r`).
    pub applied_to_body: String,
    /// `force_expressed_in_body` (default `ground`).
    pub force_expressed_in_body: String,
    /// `force_identifier`: the prefix of the force columns (`ground_force_r_v`).
    pub force_identifier: String,
    /// `point_identifier` (may be empty).
    pub point_identifier: String,
    /// `torque_identifier` (may be empty).
    pub torque_identifier: String,
    /// Line of its `applied_to_body` (or of the force) in the file, 1-based.
    pub line: u32,
}

impl ExternalForce {
    /// The column of its vertical (y) component: `force_identifier` + `y`, as OpenSim names
    /// the three components of an identifier.
    pub fn vertical_force_column(&self) -> String {
        format!("{}y", self.force_identifier)
    }
}

/// An `ExternalLoads` file.
#[derive(Debug, Clone, PartialEq)]
pub struct ExternalLoads {
    /// The file.
    pub path: PathBuf,
    /// Its forces, in file order.
    pub forces: Vec<ExternalForce>,
    /// `datafile` as written (relative to the file's folder; may not exist here).
    pub datafile: Option<String>,
}

fn error(path: &Path, line: u32, message: String) -> OsimError {
    OsimError::Model {
        path: path.to_path_buf(),
        line,
        column: 1,
        message,
    }
}

impl ExternalLoads {
    /// Reads and parses a file.
    pub fn from_file(path: impl AsRef<Path>) -> Result<Self> {
        let path = path.as_ref();
        let text = std::fs::read_to_string(path).map_err(|e| OsimError::io(path, e))?;
        Self::parse(&text, path)
    }

    /// Parses the text of an `ExternalLoads` file; `path` is used in messages. Every
    /// `ExternalForce` needs an `applied_to_body` and a `force_identifier`.
    pub fn parse(text: &str, path: impl AsRef<Path>) -> Result<Self> {
        let path = path.as_ref();
        let doc = parse_document(text, path)?;
        let src = Source::new(&doc, path);
        let root = doc.root_element();
        let loads = if tag(root) == "ExternalLoads" {
            root
        } else {
            child(root, "ExternalLoads").ok_or_else(|| {
                src.error(
                    root,
                    "no <ExternalLoads> element: not an OpenSim ExternalLoads file",
                )
            })?
        };
        let mut forces = Vec::new();
        let holder = child(loads, "objects").unwrap_or(loads);
        for node in elements(holder).filter(|n| tag(*n) == "ExternalForce") {
            forces.push(read_force(&src, node)?);
        }
        if forces.is_empty() {
            return Err(src.error(loads, "no <ExternalForce> in this ExternalLoads"));
        }
        Ok(ExternalLoads {
            path: path.to_path_buf(),
            forces,
            datafile: child_text(loads, "datafile").map(|s| s.trim().to_string()),
        })
    }

    /// Fails, naming the file, line and field, when a force is applied to a body `model`
    /// lacks.
    pub fn check_bodies(&self, model: &Model) -> Result<()> {
        for f in &self.forces {
            if !model.bodies().contains(&f.applied_to_body) {
                return Err(error(
                    &self.path,
                    f.line,
                    format!(
                        "ExternalForce '{}', field 'applied_to_body': model '{}' ({}) has no body \
                         '{}'",
                        f.name,
                        model.name(),
                        model.path().display(),
                        f.applied_to_body
                    ),
                ));
            }
        }
        Ok(())
    }

    /// The force applied to the body of side `side` (`"r"` or `"l"`): the one whose
    /// `applied_to_body` ends in `_r` / `_l` (OpenSim's `calcn_r`, `toes_l`, …). Fails naming
    /// the file when none or several are.
    pub fn force_on_side(&self, side: &str) -> Result<&ExternalForce> {
        let suffix = format!("_{side}");
        let found: Vec<&ExternalForce> = self
            .forces
            .iter()
            .filter(|f| f.applied_to_body.ends_with(&suffix))
            .collect();
        match found.as_slice() {
            [one] => Ok(one),
            _ => Err(error(
                &self.path,
                found.first().map_or(1, |f| f.line),
                format!(
                    "{} ExternalForce(s) applied to a body ending in '{suffix}' (bodies: {}): \
                     need exactly one for that foot",
                    found.len(),
                    self.forces
                        .iter()
                        .map(|f| f.applied_to_body.as_str())
                        .collect::<Vec<_>>()
                        .join(", ")
                ),
            )),
        }
    }
}

fn read_force(src: &Source<'_, '_>, node: Node<'_, '_>) -> Result<ExternalForce> {
    let name = name_of(node).to_string();
    let text = |field: &str| child_text(node, field).map(|s| s.trim().to_string());
    let required = |field: &str| {
        text(field)
            .filter(|s| !s.is_empty())
            .ok_or_else(|| src.error(node, format!("ExternalForce '{name}': no '{field}'")))
    };
    let body_node = child(node, "applied_to_body").unwrap_or(node);
    let line = src.doc.text_pos_at(body_node.range().start).row;
    Ok(ExternalForce {
        applied_to_body: required("applied_to_body")?,
        force_identifier: required("force_identifier")?,
        force_expressed_in_body: text("force_expressed_in_body")
            .filter(|s| !s.is_empty())
            .unwrap_or_else(|| "ground".into()),
        point_identifier: text("point_identifier").unwrap_or_default(),
        torque_identifier: text("torque_identifier").unwrap_or_default(),
        line,
        name,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    const TWO_FEET: &str = r#"<OpenSimDocument Version="30000"><ExternalLoads name="grf">
      <objects>
        <ExternalForce name="Right_GRF"><applied_to_body>calcn_r</applied_to_body>
          <force_identifier>ground_force_r_v</force_identifier></ExternalForce>
        <ExternalForce name="Left_GRF">
          <applied_to_body>calcn_l</applied_to_body>
          <force_identifier>ground_force_l_v</force_identifier></ExternalForce>
      </objects><datafile>grf.mot</datafile></ExternalLoads></OpenSimDocument>"#;

    #[test]
    fn feet_and_columns() {
        let e = ExternalLoads::parse(TWO_FEET, "grf.xml").unwrap();
        assert_eq!(e.forces.len(), 2);
        assert_eq!(
            e.force_on_side("r").unwrap().vertical_force_column(),
            "ground_force_r_vy"
        );
        assert_eq!(e.force_on_side("l").unwrap().applied_to_body, "calcn_l");
        assert_eq!(e.forces[1].line, 6);
        assert_eq!(e.datafile.as_deref(), Some("grf.mot"));
        let one = TWO_FEET.replace("calcn_l", "calcn_r");
        let e = ExternalLoads::parse(&one, "grf.xml").unwrap();
        assert!(
            e.force_on_side("r")
                .unwrap_err()
                .to_string()
                .contains("2 ExternalForce")
        );
        let bad = TWO_FEET.replace("<force_identifier>ground_force_l_v</force_identifier>", "");
        let msg = ExternalLoads::parse(&bad, "grf.xml")
            .unwrap_err()
            .to_string();
        assert!(
            msg.contains("Left_GRF") && msg.contains("force_identifier"),
            "{msg}"
        );
    }
}
