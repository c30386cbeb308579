//! Reading wrap objects, PathWraps and coordinate couplers.

use roxmltree::Node;

use super::Builder;
use crate::constraint::Coupler;
use crate::error::Result;
use crate::function::function_property;
use crate::model::WrapObject;
use crate::spatial::Transform;
use crate::wrap::cylinder::Cylinder;
use crate::wrap::ellipsoid::Ellipsoid;
use crate::wrap::path::PreparedWrap;
use crate::wrap::sphere::Sphere;
use crate::wrap::torus::Torus;
use crate::wrap::{CompiledWrapObject, Method, Surface, parse_quadrant};
use crate::xml::{child, child_text, component_path, last_segment, name_of, set_members, tag};

/// The wrap object classes of OpenSim 4.6, with the dimensions each must have positive.
const WRAP_CLASSES: [(&str, &[&str]); 4] = [
    ("WrapCylinder", &["radius", "length"]),
    ("WrapEllipsoid", &["dimensions"]),
    ("WrapSphere", &["radius"]),
    ("WrapTorus", &["inner_radius", "outer_radius"]),
];

/// The obstacle-set classes OpenSim 4.6 removed.
const REMOVED_CLASSES: [&str; 3] = [
    "WrapCylinderObst",
    "WrapSphereObst",
    "WrapDoubleCylinderObst",
];

impl Builder<'_, '_> {
    /// Every wrap object of every frame, in file order.
    pub(super) fn read_wrap_objects(&self) -> Result<(Vec<WrapObject>, Vec<CompiledWrapObject>)> {
        let mut public = Vec::new();
        let mut compiled = Vec::new();
        for set in self
            .model
            .descendants()
            .filter(|n| n.is_element() && tag(*n) == "WrapObjectSet")
        {
            let Some(owner) = set.parent_element() else {
                continue;
            };
            let owner_path = component_path(owner);
            let (body, x_bf) = self
                .frames
                .get(&owner_path)
                .and_then(|f| f.placed)
                .ok_or_else(|| {
                    self.src.error(
                        set,
                        format!(
                            "wrap objects of '{}': not on a body or frame",
                            name_of(owner)
                        ),
                    )
                })?;
            for object in set_members(set) {
                if tag(object) == "groups" {
                    continue;
                }
                let (w, c) = self.read_wrap_object(object, body, &x_bf)?;
                public.push(w);
                compiled.push(c);
            }
        }
        Ok((public, compiled))
    }

    fn read_wrap_object(
        &self,
        node: Node<'_, '_>,
        body: usize,
        x_bf: &Transform,
    ) -> Result<(WrapObject, CompiledWrapObject)> {
        let class = tag(node);
        let name = name_of(node);
        let what = format!("wrap object '{name}'");
        if REMOVED_CLASSES.contains(&class) {
            return Err(self.src.error(
                node,
                format!(
                    "{what}: {class} was removed in OpenSim 4.6 (with the other obstacle-set \
                     classes); use a WrapCylinder or WrapSphere"
                ),
            ));
        }
        let Some((_, dimensions)) = WRAP_CLASSES.iter().find(|(c, _)| *c == class) else {
            return Err(self.unknown_wrap_class(node, &what));
        };
        for field in *dimensions {
            let Some(at) = child(node, field) else {
                continue;
            };
            for value in self.src.numbers(at, &what)? {
                if value <= 0.0 {
                    return Err(self.src.error(
                        at,
                        format!("{what}: <{field}> must be positive, found {value}"),
                    ));
                }
            }
        }
        let rotation = self
            .src
            .fixed_child(node, "xyz_body_rotation", &what, [0.0; 3])?;
        let translation = self.src.fixed_child(node, "translation", &what, [0.0; 3])?;
        let quadrant_text = child_text(node, "quadrant").unwrap_or("all");
        let quadrant = parse_quadrant(quadrant_text).ok_or_else(|| {
            let at = child(node, "quadrant").unwrap_or(node);
            self.src.error(
                at,
                format!(
                    "{what}: quadrant '{quadrant_text}' is none of all, x, +x, -x, y, +y, -y, z, +z, -z"
                ),
            )
        })?;
        let surface = match class {
            "WrapCylinder" => Surface::Cylinder(Cylinder {
                radius: self.src.number_child(node, "radius", &what, 1.0)?,
                length: self.src.number_child(node, "length", &what, 1.0)?,
            }),
            "WrapSphere" => Surface::Sphere(Sphere {
                radius: self.src.number_child(node, "radius", &what, 0.05)?,
            }),
            "WrapEllipsoid" => Surface::Ellipsoid(Ellipsoid {
                radii: self
                    .src
                    .fixed_child(node, "dimensions", &what, [0.05; 3])?
                    .into(),
            }),
            "WrapTorus" => Surface::Torus(self.torus(node, &what)?),
            _ => return Err(self.unknown_wrap_class(node, &what)),
        };
        Ok((
            WrapObject {
                name: name.to_string(),
                class: class.to_string(),
                body: self.bodies[body].clone(),
            },
            CompiledWrapObject {
                body,
                frame: x_bf.compose(&Transform::from_xyz(rotation, translation)),
                surface,
                quadrant,
                active: self.src.bool_child(node, "active", &what, true)?,
            },
        ))
    }

    /// The error for a wrap object of none of OpenSim 4.6's classes.
    fn unknown_wrap_class(&self, node: Node<'_, '_>, what: &str) -> crate::error::OsimError {
        let class = tag(node);
        let known: Vec<&str> = WRAP_CLASSES.iter().map(|(c, _)| *c).collect();
        self.src.error(
            node,
            format!(
                "{what}: unknown wrap object class '{class}' (OpenSim 4.6 has {})",
                known.join(", ")
            ),
        )
    }

    /// A `WrapTorus`'s radii (OpenSim's defaults 0.01 and 0.05 m), the outer larger.
    fn torus(&self, node: Node<'_, '_>, what: &str) -> Result<Torus> {
        let inner = self.src.number_child(node, "inner_radius", what, 0.01)?;
        let outer = self.src.number_child(node, "outer_radius", what, 0.05)?;
        if outer <= inner {
            let at = child(node, "outer_radius").unwrap_or(node);
            return Err(self.src.error(
                at,
                format!("{what}: <outer_radius> {outer} must exceed <inner_radius> {inner}"),
            ));
        }
        Ok(Torus { inner, outer })
    }

    /// The PathWraps of a muscle's `GeometryPath` with `n_points` path points: the object
    /// names and the resolved wraps.
    pub(super) fn read_path_wraps(
        &self,
        geometry: Node<'_, '_>,
        muscle: &str,
        n_points: usize,
        objects: &[WrapObject],
    ) -> Result<(Vec<String>, Vec<PreparedWrap>)> {
        let mut names = Vec::new();
        let mut wraps = Vec::new();
        let Some(set) = child(geometry, "PathWrapSet") else {
            return Ok((names, wraps));
        };
        for wrap in set_members(set) {
            if tag(wrap) != "PathWrap" {
                continue;
            }
            let what = format!("{muscle}, PathWrap '{}'", name_of(wrap));
            let object = child_text(wrap, "socket_wrap_object")
                .or_else(|| child_text(wrap, "wrap_object"))
                .map(|t| last_segment(t.trim()))
                .unwrap_or("");
            let index = objects
                .iter()
                .position(|o| o.name == object)
                .ok_or_else(|| {
                    self.src.error(
                        wrap,
                        format!("{what}: wrap object '{object}' is not in the model"),
                    )
                })?;
            let method = match child_text(wrap, "method") {
                None => Method::Hybrid,
                Some(text) => Method::parse(text).ok_or_else(|| {
                    self.src.error(
                        wrap,
                        format!("{what}: method '{text}' is none of hybrid, midpoint, axial"),
                    )
                })?,
            };
            let range = self.src.fixed_child(wrap, "range", &what, [-1.0, -1.0])?;
            let n = n_points as f64;
            let bad = range.iter().any(|r| r.fract() != 0.0 || *r > n)
                || (range[0] >= 1.0 && range[1] >= 1.0 && range[0] > range[1])
                || n_points == 0;
            if bad {
                let at = child(wrap, "range").unwrap_or(wrap);
                return Err(self.src.error(
                    at,
                    format!(
                        "{what}: range {} {} is outside the path's {n_points} points (1-based, -1 for the end)",
                        range[0], range[1]
                    ),
                ));
            }
            let start = if range[0] < 1.0 {
                0
            } else {
                range[0] as usize - 1
            };
            let end = if range[1] < 1.0 {
                n_points - 1
            } else {
                range[1] as usize - 1
            };
            names.push(object.to_string());
            wraps.push(PreparedWrap {
                object: index,
                range: [start, end],
                method,
            });
        }
        Ok((names, wraps))
    }

    /// The model's `CoordinateCouplerConstraint`s with one independent coordinate; a note
    /// for every other constraint.
    pub(super) fn read_constraints(&mut self) -> Result<Vec<Coupler>> {
        let mut couplers = Vec::new();
        let Some(set) = child(self.model, "ConstraintSet") else {
            return Ok(couplers);
        };
        let mut ignored = Vec::new();
        for node in set_members(set) {
            if tag(node) == "groups" {
                continue;
            }
            let what = format!("{} '{}'", tag(node), name_of(node));
            if tag(node) != "CoordinateCouplerConstraint" {
                ignored.push(what);
                continue;
            }
            let enforced = self.src.bool_child(node, "isEnforced", &what, true)?
                && !self.src.bool_child(node, "isDisabled", &what, false)?;
            let independent: Vec<&str> = child_text(node, "independent_coordinate_names")
                .unwrap_or("")
                .split_whitespace()
                .collect();
            if !enforced || independent.len() != 1 {
                ignored.push(what);
                continue;
            }
            let coordinate = |name: &str| {
                self.coordinates
                    .iter()
                    .position(|c| c.name == last_segment(name))
                    .ok_or_else(|| {
                        self.src.error(
                            node,
                            format!("{what}: coordinate '{name}' is not in the model"),
                        )
                    })
            };
            let independent = coordinate(independent[0])?;
            let dependent =
                coordinate(child_text(node, "dependent_coordinate_name").unwrap_or(""))?;
            if independent == dependent {
                return Err(self
                    .src
                    .error(node, format!("{what}: couples a coordinate to itself")));
            }
            let function =
                function_property(&self.src, node, "coupled_coordinates_function", &what)?
                    .ok_or_else(|| {
                        self.src
                            .error(node, format!("{what}: no <coupled_coordinates_function>"))
                    })?;
            couplers.push(Coupler {
                name: name_of(node).to_string(),
                independent,
                dependent,
                function,
                scale: self.src.number_child(node, "scale_factor", &what, 1.0)?,
            });
        }
        if let Some((a, b)) = couplers.iter().find_map(|a| {
            couplers
                .iter()
                .find(|b| b.dependent == a.dependent && b.name != a.name)
                .map(|b| (a, b))
        }) {
            return Err(self.src.error(
                set,
                format!(
                    "constraints '{}' and '{}' both drive coordinate '{}'",
                    a.name, b.name, self.coordinates[a.dependent].name
                ),
            ));
        }
        if let Some((a, b)) = couplers.iter().find_map(|a| {
            couplers
                .iter()
                .find(|b| b.dependent == a.independent)
                .map(|b| (a, b))
        }) {
            return Err(self.src.error(
                set,
                format!(
                    "constraint '{}' follows coordinate '{}', which constraint '{}' drives: chains of couplers are not supported",
                    a.name, self.coordinates[a.independent].name, b.name
                ),
            ));
        }
        if !ignored.is_empty() {
            self.notes.push(format!(
                "{} constraint(s) are ignored ({}): coordinates they couple must be given in the motion",
                ignored.len(),
                ignored.join(", ")
            ));
        }
        Ok(couplers)
    }
}
