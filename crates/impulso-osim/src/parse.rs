//! Reading an `.osim` document into a [`Model`].
//!
//! Both layouts are read:
//! * OpenSim 4 (`Version` ≥ 30500): `<Ground>`, `<BodySet>`, a `<JointSet>` whose joints name
//!   their frames through sockets (`socket_parent_frame`, `socket_child_frame`), usually
//!   `PhysicalOffsetFrame`s in the joint's `<frames>`; path points name their frame
//!   (`socket_parent_frame`) and coordinates (`socket_coordinate`, `socket_x_coordinate`, …).
//! * OpenSim 3: each `<Body>` holds its `<Joint>` with `parent_body`, `location_in_parent`,
//!   `orientation_in_parent`, `location`, `orientation` and a `<CoordinateSet>`; path points
//!   name their `<body>` and `<coordinate>`.

use std::collections::HashMap;
use std::path::Path;

use roxmltree::{Node, NodeId};

use crate::error::Result;
use crate::function::{Function, function_property};
use crate::kinematics::{AxisMotion, JointKinematics, Tree, TreeError};
use crate::model::{
    CompiledPath, CompiledPoint, Coordinate, Joint, Model, MotionType, MovingComponent,
    MovingPoint, Muscle, PathPoint, PathPointKind, PointGeometry, WrapObject,
};
use crate::params::{DEFAULT_PARAMETERS, MuscleParameters};
use crate::spatial::{Transform, Vec3};
mod curves;
mod wraps;

use crate::xml::{
    Source, child, child_text, component_path, elements, last_segment, name_of, parse_document,
    resolve_path, set_members, tag,
};

/// The path point classes Impulso reads.
const POINT_CLASSES: [&str; 3] = ["PathPoint", "ConditionalPathPoint", "MovingPathPoint"];

/// A joint's rotation axes, translation axes and coordinates (in the order its axes use them).
type JointAxes = ([AxisMotion; 3], [AxisMotion; 3], Vec<Coordinate>);

/// A frame a socket can name: a body or an offset frame on one.
struct FrameEntry<'a, 'input> {
    node: Node<'a, 'input>,
    /// `Some` once placed on a body.
    placed: Option<(usize, Transform)>,
}

struct Builder<'a, 'input> {
    src: Source<'a, 'input>,
    model: Node<'a, 'input>,
    bodies: Vec<String>,
    body_paths: Vec<String>,
    body_index: HashMap<String, usize>,
    frames: HashMap<String, FrameEntry<'a, 'input>>,
    frames_by_name: HashMap<String, Vec<String>>,
    coordinates: Vec<Coordinate>,
    joints: Vec<Joint>,
    kinematics: Vec<JointKinematics>,
    joint_nodes: Vec<NodeId>,
    notes: Vec<String>,
}

/// Parses the text of an `.osim` file.
pub(crate) fn parse_model(text: &str, path: &Path) -> Result<Model> {
    let doc = parse_document(text, path)?;
    let src = Source::new(&doc, path);
    let root = doc.root_element();
    let version = root
        .attribute("Version")
        .and_then(|v| v.trim().parse().ok());
    let model = if tag(root) == "Model" {
        root
    } else {
        child(root, "Model")
            .ok_or_else(|| src.error(root, "no <Model> element: not an OpenSim model"))?
    };
    let mut b = Builder {
        src,
        model,
        bodies: Vec::new(),
        body_paths: Vec::new(),
        body_index: HashMap::new(),
        frames: HashMap::new(),
        frames_by_name: HashMap::new(),
        coordinates: Vec::new(),
        joints: Vec::new(),
        kinematics: Vec::new(),
        joint_nodes: Vec::new(),
        notes: Vec::new(),
    };
    b.read_bodies_and_frames()?;
    b.read_joints()?;
    b.note_angular_velocity_joints();
    let tree = b.build_tree()?;
    let (wrap_objects, wraps) = b.read_wrap_objects()?;
    let (muscles, paths) = b.read_muscles(&wrap_objects)?;
    let couplers = b.read_constraints()?;
    Ok(Model {
        name: name_of(model).to_string(),
        path: path.to_path_buf(),
        version,
        bodies: b.bodies,
        joints: b.joints,
        coordinates: b.coordinates,
        muscles,
        paths,
        wrap_objects,
        wraps,
        couplers,
        notes: b.notes,
        tree,
    })
}

impl<'a, 'input> Builder<'a, 'input> {
    fn add_body(&mut self, node: Node<'a, 'input>, name: &str) {
        let index = self.bodies.len();
        self.bodies.push(name.to_string());
        self.body_paths.push(component_path(node));
        self.body_index.insert(name.to_string(), index);
        self.add_frame(node, Some((index, Transform::IDENTITY)));
    }

    fn add_frame(&mut self, node: Node<'a, 'input>, placed: Option<(usize, Transform)>) {
        let path = component_path(node);
        self.frames_by_name
            .entry(name_of(node).to_string())
            .or_default()
            .push(path.clone());
        self.frames.insert(path, FrameEntry { node, placed });
    }

    /// Ground, the bodies and every `PhysicalOffsetFrame`, each placed on its body.
    fn read_bodies_and_frames(&mut self) -> Result<()> {
        let body_nodes: Vec<Node<'a, 'input>> = match child(self.model, "BodySet") {
            Some(set) => set_members(set)
                .into_iter()
                .filter(|n| tag(*n) == "Body")
                .collect(),
            None => Vec::new(),
        };
        match child(self.model, "Ground") {
            Some(ground) => {
                let name = match name_of(ground) {
                    "" => "ground",
                    n => n,
                };
                self.add_body(ground, name);
            }
            None => {
                // OpenSim 3: ground is the body called "ground".
                let ground = body_nodes
                    .iter()
                    .find(|n| name_of(**n) == "ground")
                    .ok_or_else(|| {
                        self.src.error(
                            self.model,
                            "the model has neither <Ground> nor a body called 'ground'",
                        )
                    })?;
                self.add_body(*ground, "ground");
            }
        }
        for node in body_nodes {
            let name = name_of(node);
            if name.is_empty() {
                return Err(self.src.error(node, "a <Body> without a name"));
            }
            if self.body_index.contains_key(name) {
                if name == "ground"
                    && self.bodies[0] == "ground"
                    && child(self.model, "Ground").is_none()
                {
                    continue;
                }
                return Err(self
                    .src
                    .error(node, format!("body '{name}' is defined twice")));
            }
            self.add_body(node, name);
        }
        let offsets: Vec<Node<'a, 'input>> = self
            .model
            .descendants()
            .filter(|n| n.is_element() && tag(*n) == "PhysicalOffsetFrame")
            .collect();
        for node in offsets {
            self.add_frame(node, None);
        }
        let paths: Vec<String> = self.frames.keys().cloned().collect();
        for path in paths {
            self.place_frame(&path, 0)?;
        }
        Ok(())
    }

    /// Places an offset frame on its body by following its `socket_parent` chain.
    fn place_frame(&mut self, path: &str, depth: usize) -> Result<(usize, Transform)> {
        let entry = &self.frames[path];
        if let Some(placed) = entry.placed {
            return Ok(placed);
        }
        let node = entry.node;
        let what = format!("frame '{path}'");
        if depth > 64 {
            return Err(self
                .src
                .error(node, format!("{what}: its parent frames form a cycle")));
        }
        let parent = child_text(node, "socket_parent")
            .ok_or_else(|| self.src.error(node, format!("{what}: no <socket_parent>")))?;
        let parent_path = self.find_frame_path(path, parent).ok_or_else(|| {
            self.src.error(
                node,
                format!("{what}: parent frame '{parent}' is not in the model"),
            )
        })?;
        if parent_path == path {
            return Err(self.src.error(node, format!("{what}: is its own parent")));
        }
        let translation = self.src.fixed_child(node, "translation", &what, [0.0; 3])?;
        let orientation = self.src.fixed_child(node, "orientation", &what, [0.0; 3])?;
        let (body, x_body_parent) = self.place_frame(&parent_path, depth + 1)?;
        let placed = (
            body,
            x_body_parent.compose(&Transform::from_xyz(orientation, translation)),
        );
        if let Some(entry) = self.frames.get_mut(path) {
            entry.placed = Some(placed);
        }
        Ok(placed)
    }

    /// The registered path of the frame a socket names, resolved like OpenSim: relative to
    /// the socket's owner, else absolute, else by a unique frame name.
    fn find_frame_path(&self, owner: &str, target: &str) -> Option<String> {
        let mut candidates = vec![resolve_path(owner, target)];
        // OpenSim resolves a relative socket path from the owner, and older files write
        // them relative to the owner's parent.
        if let Some((parent, _)) = owner.rsplit_once('/') {
            candidates.push(resolve_path(parent, target));
        }
        candidates.push(resolve_path("/", target));
        if let Some(found) = candidates.into_iter().find(|c| self.frames.contains_key(c)) {
            return Some(found);
        }
        let name = last_segment(target);
        if let Some(&body) = self.body_index.get(name) {
            return Some(self.body_paths[body].clone());
        }
        match self.frames_by_name.get(name).map(Vec::as_slice) {
            Some([only]) => Some(only.clone()),
            _ => None,
        }
    }

    /// The body and pose of the frame a socket names.
    fn frame(&self, owner: &str, target: &str) -> Option<(usize, Transform)> {
        let path = self.find_frame_path(owner, target)?;
        self.frames[&path].placed
    }

    fn body_by_name(&self, name: &str) -> Option<usize> {
        self.body_index.get(last_segment(name)).copied()
    }

    fn joint_elements(&self) -> Vec<(Node<'a, 'input>, Option<Node<'a, 'input>>)> {
        if let Some(set) = child(self.model, "JointSet") {
            return set_members(set).into_iter().map(|n| (n, None)).collect();
        }
        // OpenSim 3: <Body><Joint><CustomJoint …/></Joint></Body>.
        let mut joints = Vec::new();
        if let Some(set) = child(self.model, "BodySet") {
            for body in set_members(set) {
                if let Some(holder) = child(body, "Joint")
                    && let Some(joint) = elements(holder).next()
                {
                    joints.push((joint, Some(body)));
                }
            }
        }
        joints
    }

    fn read_joints(&mut self) -> Result<()> {
        for (node, owner_body) in self.joint_elements() {
            self.read_joint(node, owner_body)?;
        }
        Ok(())
    }

    fn read_joint(
        &mut self,
        node: Node<'a, 'input>,
        owner_body: Option<Node<'a, 'input>>,
    ) -> Result<()> {
        let class = tag(node).to_string();
        let name = name_of(node).to_string();
        let what = format!("joint '{name}'");
        let jpath = component_path(node);
        let ((parent_body, parent_offset), (child_body, child_offset)) = match owner_body {
            Some(body_node) => {
                let child_body = self.body_by_name(name_of(body_node)).ok_or_else(|| {
                    self.src
                        .error(body_node, format!("{what}: its body is not in the model"))
                })?;
                let parent = child_text(node, "parent_body")
                    .ok_or_else(|| self.src.error(node, format!("{what}: no <parent_body>")))?;
                let parent_body = self.body_by_name(parent).ok_or_else(|| {
                    self.src.error(
                        node,
                        format!("{what}: parent body '{parent}' is not in the model"),
                    )
                })?;
                let location_in_parent =
                    self.src
                        .fixed_child(node, "location_in_parent", &what, [0.0; 3])?;
                let orientation_in_parent =
                    self.src
                        .fixed_child(node, "orientation_in_parent", &what, [0.0; 3])?;
                let location = self.src.fixed_child(node, "location", &what, [0.0; 3])?;
                let orientation = self.src.fixed_child(node, "orientation", &what, [0.0; 3])?;
                (
                    (
                        parent_body,
                        Transform::from_xyz(orientation_in_parent, location_in_parent),
                    ),
                    (child_body, Transform::from_xyz(orientation, location)),
                )
            }
            None => {
                let socket = |which: &str| -> Result<(usize, Transform)> {
                    let target = child_text(node, which)
                        .ok_or_else(|| self.src.error(node, format!("{what}: no <{which}>")))?;
                    self.frame(&jpath, target).ok_or_else(|| {
                        self.src.error(
                            node,
                            format!("{what}: frame '{target}' ({which}) is not in the model"),
                        )
                    })
                };
                (
                    socket("socket_parent_frame")?,
                    socket("socket_child_frame")?,
                )
            }
        };
        let coordinate_nodes: Vec<Node<'a, 'input>> = match child(node, "coordinates") {
            Some(list) => elements(list).filter(|n| tag(*n) == "Coordinate").collect(),
            None => match child(node, "CoordinateSet") {
                Some(set) => set_members(set)
                    .into_iter()
                    .filter(|n| tag(*n) == "Coordinate")
                    .collect(),
                None => Vec::new(),
            },
        };
        let mut local: Vec<Coordinate> = Vec::new();
        for c in &coordinate_nodes {
            local.push(self.read_coordinate(*c, &name)?);
        }
        let (rotations, translations, local) = if class == "CustomJoint" {
            self.spatial_transform(node, &what, &name, local)?
        } else {
            self.standard_joint(node, &class, &what, local)?
        };
        let unsupported = match class.as_str() {
            "CustomJoint" | "PinJoint" | "SliderJoint" | "UniversalJoint" | "GimbalJoint"
            | "BallJoint" | "FreeJoint" | "PlanarJoint" | "WeldJoint" => None,
            _ => Some(class.clone()),
        };
        let first = self.coordinates.len();
        for c in &local {
            if let Some(other) = self.coordinates.iter().find(|o| o.name == c.name) {
                return Err(self.src.error(
                    node,
                    format!(
                        "{what}: coordinate '{}' is already a coordinate of joint '{}'",
                        c.name, other.joint
                    ),
                ));
            }
        }
        let names = local.iter().map(|c| c.name.clone()).collect();
        self.coordinates.extend(local);
        let globalise = |mut axis: AxisMotion| {
            axis.coordinate = axis.coordinate.map(|c| c + first);
            axis
        };
        let [r0, r1, r2] = rotations;
        let [t0, t1, t2] = translations;
        self.kinematics.push(JointKinematics {
            parent_body,
            parent_offset,
            child_body,
            child_offset,
            rotations: [globalise(r0), globalise(r1), globalise(r2)],
            translations: [globalise(t0), globalise(t1), globalise(t2)],
            unsupported,
        });
        self.joints.push(Joint {
            name,
            class,
            parent_body: self.bodies[parent_body].clone(),
            child_body: self.bodies[child_body].clone(),
            coordinates: names,
        });
        self.joint_nodes.push(node.id());
        Ok(())
    }

    fn read_coordinate(&self, node: Node<'_, '_>, joint: &str) -> Result<Coordinate> {
        let name = name_of(node).to_string();
        let what = format!("coordinate '{name}'");
        if name.is_empty() {
            return Err(self.src.error(
                node,
                format!("joint '{joint}': a <Coordinate> without a name"),
            ));
        }
        let range = self.src.fixed_child(node, "range", &what, [-10.0, 10.0])?;
        if range[0] > range[1] {
            return Err(self.src.error(
                node,
                format!(
                    "{what}: range [{}, {}] has its minimum above its maximum",
                    range[0], range[1]
                ),
            ));
        }
        let motion_type = match child_text(node, "motion_type") {
            Some("translational") => MotionType::Translational,
            Some("coupled") => MotionType::Coupled,
            _ => MotionType::Rotational,
        };
        Ok(Coordinate {
            name,
            joint: joint.to_string(),
            motion_type,
            default_value: self.src.number_child(node, "default_value", &what, 0.0)?,
            range,
            locked: self.src.bool_child(node, "locked", &what, false)?,
            clamped: self.src.bool_child(node, "clamped", &what, false)?,
        })
    }

    /// A `CustomJoint`'s six transform axes; coordinates in the order the axes name them
    /// (as OpenSim reorders them), motion types as OpenSim infers them.
    fn spatial_transform(
        &self,
        node: Node<'_, '_>,
        what: &str,
        joint: &str,
        mut listed: Vec<Coordinate>,
    ) -> Result<JointAxes> {
        let transform = child(node, "SpatialTransform").ok_or_else(|| {
            self.src.error(
                node,
                format!("{what}: a CustomJoint without <SpatialTransform>"),
            )
        })?;
        let names = [
            "rotation1",
            "rotation2",
            "rotation3",
            "translation1",
            "translation2",
            "translation3",
        ];
        let mut ordered: Vec<Coordinate> = Vec::new();
        let mut axes: Vec<AxisMotion> = Vec::with_capacity(6);
        let mut motion: Vec<Option<MotionType>> = Vec::new();
        for (i, axis_name) in names.iter().enumerate() {
            let default_axis = [Vec3::x(), Vec3::y(), Vec3::z()][i % 3];
            let axis_node = elements(transform)
                .find(|n| tag(*n) == "TransformAxis" && name_of(*n) == *axis_name);
            let Some(axis_node) = axis_node else {
                axes.push(AxisMotion::fixed(default_axis));
                continue;
            };
            let awhat = format!("{what}, {axis_name}");
            let coordinate_names: Vec<&str> = child_text(axis_node, "coordinates")
                .map(|t| t.split_whitespace().collect())
                .unwrap_or_default();
            if coordinate_names.len() > 1 {
                return Err(self.src.error(
                    axis_node,
                    format!("{awhat}: functions of several coordinates are not supported"),
                ));
            }
            let raw = self
                .src
                .fixed_child(axis_node, "axis", &awhat, default_axis.into())?;
            let axis = Vec3::from(raw);
            if axis.norm() < 1e-12 {
                return Err(self
                    .src
                    .error(axis_node, format!("{awhat}: the axis is zero")));
            }
            let function = function_property(&self.src, axis_node, "function", &awhat)?;
            let coordinate = match coordinate_names.first() {
                Some(cname) => {
                    let index = match ordered.iter().position(|c| c.name == *cname) {
                        Some(k) => k,
                        None => {
                            let c = match listed.iter().position(|c| c.name == *cname) {
                                Some(k) => listed.remove(k),
                                // OpenSim creates a coordinate the file does not list.
                                None => Coordinate {
                                    name: cname.to_string(),
                                    joint: joint.to_string(),
                                    motion_type: MotionType::Coupled,
                                    default_value: 0.0,
                                    range: [-10.0, 10.0],
                                    locked: false,
                                    clamped: false,
                                },
                            };
                            ordered.push(c);
                            motion.push(None);
                            ordered.len() - 1
                        }
                    };
                    Some(index)
                }
                None => None,
            };
            let function = match (function, coordinate) {
                (Some(f), _) => f,
                (None, Some(_)) => Function::Linear {
                    slope: 1.0,
                    intercept: 0.0,
                },
                (None, None) => Function::Constant(0.0),
            };
            if let Some(k) = coordinate {
                // OpenSim's CustomJoint::constructCoordinates: slope ±1 linear → pure rotation or
                // translation (the last such axis wins), anything else → coupled unless pure.
                motion[k] = match function.linear_slope() {
                    Some(s) if s == 1.0 || s == -1.0 => Some(if i < 3 {
                        MotionType::Rotational
                    } else {
                        MotionType::Translational
                    }),
                    _ => Some(motion[k].unwrap_or(MotionType::Coupled)),
                };
            }
            axes.push(AxisMotion {
                axis: axis.normalize(),
                coordinate,
                function,
            });
        }
        for (c, m) in ordered.iter_mut().zip(&motion) {
            c.motion_type = m.unwrap_or(MotionType::Coupled);
        }
        // Coordinates listed but used by no axis stay, after the others.
        ordered.extend(listed);
        let mut it = axes.into_iter();
        let mut next = || it.next().unwrap_or_else(|| AxisMotion::fixed(Vec3::x()));
        let rotations = [next(), next(), next()];
        let translations = [next(), next(), next()];
        Ok((rotations, translations, ordered))
    }

    /// The joints with fixed axes, written as spatial transforms (Simbody's mobilizers).
    fn standard_joint(
        &self,
        node: Node<'_, '_>,
        class: &str,
        what: &str,
        mut coordinates: Vec<Coordinate>,
    ) -> Result<JointAxes> {
        use MotionType::{Rotational as R, Translational as T};
        let (x, y, z) = (Vec3::x(), Vec3::y(), Vec3::z());
        // (rotation axes driven by coordinates 0.., translation axes driven by the next ones)
        let (rotations, translations): (Vec<Vec3>, Vec<Vec3>) = match class {
            "PinJoint" => (vec![z], vec![]),
            "SliderJoint" => (vec![], vec![x]),
            "UniversalJoint" => (vec![x, y], vec![]),
            "GimbalJoint" | "BallJoint" => (vec![x, y, z], vec![]),
            "FreeJoint" => (vec![x, y, z], vec![x, y, z]),
            "PlanarJoint" => (vec![z], vec![x, y]),
            "WeldJoint" => (vec![], vec![]),
            _ => {
                for c in &mut coordinates {
                    c.motion_type = MotionType::Coupled;
                }
                return Ok((
                    [
                        AxisMotion::fixed(x),
                        AxisMotion::fixed(y),
                        AxisMotion::fixed(z),
                    ],
                    [
                        AxisMotion::fixed(x),
                        AxisMotion::fixed(y),
                        AxisMotion::fixed(z),
                    ],
                    coordinates,
                ));
            }
        };
        let needed = rotations.len() + translations.len();
        if coordinates.len() != needed {
            return Err(self.src.error(
                node,
                format!(
                    "{what}: a {class} needs {needed} coordinate(s), the file lists {}",
                    coordinates.len()
                ),
            ));
        }
        let fill = |driven: &[Vec3], first: usize| -> [AxisMotion; 3] {
            // Remaining fixed axes complete a right-handed set; they never move.
            let mut out = [
                AxisMotion::fixed(x),
                AxisMotion::fixed(y),
                AxisMotion::fixed(z),
            ];
            for (k, axis) in driven.iter().enumerate() {
                out[k] = AxisMotion::driven(*axis, first + k);
            }
            out
        };
        for (k, c) in coordinates.iter_mut().enumerate() {
            c.motion_type = if k < rotations.len() { R } else { T };
        }
        Ok((
            fill(&rotations, 0),
            fill(&translations, rotations.len()),
            coordinates,
        ))
    }

    fn build_tree(&mut self) -> Result<Tree> {
        let joints = std::mem::take(&mut self.kinematics);
        Tree::build(joints, self.bodies.len()).map_err(|e| {
            let (j, message) = match e {
                TreeError::SelfLoop(j) => (j, "connects a body to itself"),
                TreeError::ClosesLoop(j) => (
                    j,
                    "connects two bodies that other joints already connect (closed kinematic loops are not supported)",
                ),
            };
            let node = self
                .src
                .doc
                .get_node(self.joint_nodes[j])
                .unwrap_or_else(|| self.src.doc.root_element());
            self.src.error(node, format!("joint '{}' {message}", self.joints[j].name))
        })
    }

    fn note_angular_velocity_joints(&mut self) {
        let joints: Vec<String> = self
            .joints
            .iter()
            .filter(|j| j.class == "BallJoint" || j.class == "FreeJoint")
            .map(|j| format!("{} '{}'", j.class, j.name))
            .collect();
        if !joints.is_empty() {
            self.notes.push(format!(
                "moment arms about the rotations of {} are -dl/dq with q the body-fixed x-y-z angles; \
                 OpenSim's computeMomentArm reports them about the parent frame's axes instead",
                joints.join(", ")
            ));
        }
    }

    fn read_muscles(&mut self, objects: &[WrapObject]) -> Result<(Vec<Muscle>, Vec<CompiledPath>)> {
        let mut muscles = Vec::new();
        let mut paths = Vec::new();
        let mut other_paths = Vec::new();
        let Some(set) = child(self.model, "ForceSet") else {
            return Ok((muscles, paths));
        };
        for force in set_members(set) {
            let class = tag(force);
            let geometry = child(force, "GeometryPath");
            let function_based = child(force, "FunctionBasedPath");
            let is_muscle =
                class.contains("Muscle") || child(force, "max_isometric_force").is_some();
            if geometry.is_none() && function_based.is_none() {
                continue;
            }
            if !is_muscle {
                other_paths.push(format!("{class} '{}'", name_of(force)));
                continue;
            }
            let (muscle, path) = self.read_muscle(force, geometry, objects)?;
            if muscles.iter().any(|m: &Muscle| m.name == muscle.name) {
                return Err(self
                    .src
                    .error(force, format!("muscle '{}' is defined twice", muscle.name)));
            }
            muscles.push(muscle);
            paths.push(path);
        }
        if !other_paths.is_empty() {
            self.notes.push(format!(
                "{} path actuator(s) that are not muscles are not read: {}",
                other_paths.len(),
                other_paths.join(", ")
            ));
        }
        Ok((muscles, paths))
    }

    fn read_muscle(
        &self,
        node: Node<'_, '_>,
        geometry: Option<Node<'_, '_>>,
        objects: &[WrapObject],
    ) -> Result<(Muscle, CompiledPath)> {
        let name = name_of(node).to_string();
        let what = format!("muscle '{name}'");
        let mut values = [0.0; 5];
        for (value, (field, default)) in values.iter_mut().zip(DEFAULT_PARAMETERS) {
            *value = self.src.number_child(node, field, &what, default)?;
        }
        let parameters = MuscleParameters::new(
            values[0], values[1], values[2], values[3], values[4],
        )
        .map_err(|e| {
            let at = child(node, e.field).unwrap_or(node);
            self.src.error(at, format!("{what}: {e}"))
        })?;
        let class = tag(node).to_string();
        let curves = curves::read_curves(&self.src, node, &class, &what)?;
        let ignore_tendon_compliance =
            self.src
                .bool_child(node, "ignore_tendon_compliance", &what, false)?;
        let mut muscle = Muscle {
            name,
            class,
            parameters,
            curves,
            ignore_tendon_compliance,
            path_points: Vec::new(),
            wrap_objects: Vec::new(),
        };
        let Some(geometry) = geometry else {
            let path = CompiledPath {
                points: Vec::new(),
                wraps: Vec::new(),
                unsupported: Some("its path is a FunctionBasedPath, not a path of points".into()),
            };
            return Ok((muscle, path));
        };
        let mut points = Vec::new();
        if let Some(set) = child(geometry, "PathPointSet") {
            for point in set_members(set) {
                if tag(point) == "groups" {
                    continue;
                }
                let (public, compiled) = self.read_point(point, &what)?;
                muscle.path_points.push(public);
                points.push(compiled);
            }
        }
        let (names, wraps) = self.read_path_wraps(geometry, &what, points.len(), objects)?;
        muscle.wrap_objects = names;
        Ok((
            muscle,
            CompiledPath {
                points,
                wraps,
                unsupported: None,
            },
        ))
    }

    fn coordinate_by_socket(
        &self,
        node: Node<'_, '_>,
        socket: &str,
        legacy: &str,
        what: &str,
    ) -> Result<Option<usize>> {
        let Some(text) = child_text(node, socket).or_else(|| child_text(node, legacy)) else {
            return Ok(None);
        };
        let name = last_segment(text);
        match self.coordinates.iter().position(|c| c.name == name) {
            Some(i) => Ok(Some(i)),
            None => Err(self.src.error(
                node,
                format!("{what}: coordinate '{text}' is not in the model"),
            )),
        }
    }

    fn read_point(&self, node: Node<'_, '_>, muscle: &str) -> Result<(PathPoint, CompiledPoint)> {
        let class = tag(node);
        let name = name_of(node).to_string();
        let what = format!("{muscle}, path point '{name}'");
        if !POINT_CLASSES.contains(&class) {
            return Err(self.src.error(
                node,
                format!(
                    "{what}: path point type '{class}' is not supported (supported: {})",
                    POINT_CLASSES.join(", ")
                ),
            ));
        }
        let owner = component_path(node);
        let (body, frame) = if let Some(target) = child_text(node, "socket_parent_frame") {
            self.frame(&owner, target).ok_or_else(|| {
                self.src.error(
                    node,
                    format!("{what}: frame '{target}' is not in the model"),
                )
            })?
        } else if let Some(body) = child_text(node, "body") {
            let index = self.body_by_name(body).ok_or_else(|| {
                self.src
                    .error(node, format!("{what}: body '{body}' is not in the model"))
            })?;
            (index, Transform::IDENTITY)
        } else {
            return Err(self
                .src
                .error(node, format!("{what}: no <socket_parent_frame> or <body>")));
        };
        let location = Vec3::from(self.src.fixed_child(node, "location", &what, [0.0; 3])?);
        let (kind, geometry) = match class {
            "ConditionalPathPoint" => {
                let coordinate = self
                    .coordinate_by_socket(node, "socket_coordinate", "coordinate", &what)?
                    .ok_or_else(|| {
                        self.src.error(
                            node,
                            format!("{what}: a ConditionalPathPoint without a coordinate"),
                        )
                    })?;
                let range = self.src.fixed_child(node, "range", &what, [0.0, 0.0])?;
                (
                    PathPointKind::Conditional {
                        coordinate: self.coordinates[coordinate].name.clone(),
                        range,
                    },
                    PointGeometry::Conditional {
                        location: frame.apply(&location),
                        coordinate,
                        range,
                    },
                )
            }
            "MovingPathPoint" => {
                let mut names: [Option<String>; 3] = [None, None, None];
                let mut components = Vec::with_capacity(3);
                for (k, axis) in ["x", "y", "z"].iter().enumerate() {
                    let coordinate = self.coordinate_by_socket(
                        node,
                        &format!("socket_{axis}_coordinate"),
                        &format!("{axis}_coordinate"),
                        &what,
                    )?;
                    let function =
                        function_property(&self.src, node, &format!("{axis}_location"), &what)?
                            .unwrap_or(Function::Constant(0.0));
                    names[k] = coordinate.map(|c| self.coordinates[c].name.clone());
                    components.push(MovingComponent {
                        coordinate,
                        range: coordinate.map_or([0.0, 0.0], |c| self.coordinates[c].range),
                        function,
                    });
                }
                let mut it = components.into_iter();
                let mut next = || {
                    it.next().unwrap_or(MovingComponent {
                        coordinate: None,
                        function: Function::Constant(0.0),
                        range: [0.0, 0.0],
                    })
                };
                (
                    PathPointKind::Moving { coordinates: names },
                    PointGeometry::Moving(Box::new(MovingPoint {
                        frame,
                        components: [next(), next(), next()],
                    })),
                )
            }
            _ => (
                PathPointKind::Fixed,
                PointGeometry::Fixed(frame.apply(&location)),
            ),
        };
        Ok((
            PathPoint {
                name,
                body: self.bodies[body].clone(),
                kind,
            },
            CompiledPoint { body, geometry },
        ))
    }
}
