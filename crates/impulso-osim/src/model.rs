//! The model as read from an `.osim` file: bodies, joints, coordinates, muscles with their
//! parameters and paths, and wrap objects.

use std::path::{Path, PathBuf};

use serde::Serialize;

use crate::constraint::Coupler;
use crate::curves::MuscleCurves;
use crate::error::{OsimError, Result};
use crate::evaluator::MtuEvaluator;
use crate::function::Function;
use crate::kinematics::Tree;
use crate::params::MuscleParameters;
use crate::spatial::{Transform, Vec3};
use crate::wrap::CompiledWrapObject;
use crate::wrap::path::PreparedWrap;

/// How a coordinate moves its joint (OpenSim's `Coordinate::MotionType`). It decides whether
/// a motion file's `inDegrees=yes` converts the coordinate: only rotational ones are.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub enum MotionType {
    /// An angle, radians.
    Rotational,
    /// A displacement, metres.
    Translational,
    /// Neither purely (e.g. it drives an axis through a spline or a scaled function).
    Coupled,
}

/// A generalised coordinate.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Coordinate {
    /// Name, e.g. `knee_angle_r`.
    pub name: String,
    /// The joint it belongs to.
    pub joint: String,
    /// Rotational, translational or coupled.
    pub motion_type: MotionType,
    /// Value before any is set (rad or m).
    pub default_value: f64,
    /// `[min, max]` (rad or m).
    pub range: [f64; 2],
    /// Whether OpenSim holds it at its default value.
    pub locked: bool,
    /// Whether OpenSim keeps it inside its range.
    pub clamped: bool,
}

/// A joint.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Joint {
    /// Name, e.g. `knee_r`.
    pub name: String,
    /// OpenSim class, e.g. `CustomJoint`, `PinJoint`.
    pub class: String,
    /// The body of its parent frame.
    pub parent_body: String,
    /// The body of its child frame.
    pub child_body: String,
    /// Its coordinates, in order.
    pub coordinates: Vec<String>,
}

/// What kind of path point a point is.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub enum PathPointKind {
    /// Fixed in its body (`PathPoint`).
    Fixed,
    /// Fixed in its body, part of the path only while `coordinate` is within `range`
    /// (`ConditionalPathPoint`; OpenSim widens the range by 1e-5 on both sides).
    Conditional {
        /// The coordinate tested.
        coordinate: String,
        /// `[min, max]`.
        range: [f64; 2],
    },
    /// Its location in its body is a function of coordinates (`MovingPathPoint`), one per
    /// axis x, y, z (`None`: a constant).
    Moving {
        /// The coordinate each of x, y, z depends on.
        coordinates: [Option<String>; 3],
    },
}

/// A point of a muscle path.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PathPoint {
    /// Name, e.g. `rect_fem_r-P2`.
    pub name: String,
    /// The body it is attached to (through its frame).
    pub body: String,
    /// Fixed, conditional or moving.
    pub kind: PathPointKind,
}

/// A muscle (any OpenSim muscle class).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Muscle {
    /// Name, e.g. `rect_fem_r`.
    pub name: String,
    /// OpenSim class, e.g. `Thelen2003Muscle`.
    pub class: String,
    /// Its parameters.
    pub parameters: MuscleParameters,
    /// Its force-curve properties, when its class is `Thelen2003Muscle` or
    /// `Millard2012EquilibriumMuscle` (OpenSim's defaults for those the file leaves out).
    pub curves: Option<MuscleCurves>,
    /// `ignore_tendon_compliance`: OpenSim treats its tendon as rigid (default false).
    pub ignore_tendon_compliance: bool,
    /// The points of its path, in order.
    pub path_points: Vec<PathPoint>,
    /// The wrap objects its path wraps over (empty for a path of points only).
    pub wrap_objects: Vec<String>,
}

/// A wrap object: `WrapCylinder`, `WrapSphere`, `WrapEllipsoid` or `WrapTorus` (all computed).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct WrapObject {
    /// Name.
    pub name: String,
    /// OpenSim class, e.g. `WrapCylinder`.
    pub class: String,
    /// The body it is fixed to.
    pub body: String,
}

/// How a path point's location is computed, in its body's frame.
#[derive(Debug, Clone, PartialEq)]
pub(crate) enum PointGeometry {
    /// A fixed location.
    Fixed(Vec3),
    /// A fixed location, active while `coordinate` ∈ `[range₀ − 1e-5, range₁ + 1e-5]`.
    Conditional {
        /// Location in the body.
        location: Vec3,
        /// Model index of the coordinate.
        coordinate: usize,
        /// `[min, max]` as written.
        range: [f64; 2],
    },
    /// `location = X_BF · (x(q), y(q), z(q))` with F the point's frame.
    Moving(Box<MovingPoint>),
}

/// The location rule of a moving point.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct MovingPoint {
    /// The point's frame in its body.
    pub frame: Transform,
    /// x, y, z.
    pub components: [MovingComponent; 3],
}

/// One coordinate function of a moving point.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct MovingComponent {
    /// Model index of the coordinate, `None` for a constant (evaluated at 0, as OpenSim does).
    pub coordinate: Option<usize>,
    /// The function.
    pub function: Function,
    /// The coordinate's range: OpenSim clamps the coordinate to it before evaluating.
    pub range: [f64; 2],
}

/// A path point ready for evaluation.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct CompiledPoint {
    /// Model index of the body.
    pub body: usize,
    /// Location rule.
    pub geometry: PointGeometry,
}

/// A muscle path ready for evaluation, or the reason it cannot be evaluated.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct CompiledPath {
    /// The points.
    pub points: Vec<CompiledPoint>,
    /// Its PathWraps, in order.
    pub wraps: Vec<PreparedWrap>,
    /// `Some(reason)` when the path is not made of points (e.g. a `FunctionBasedPath`).
    pub unsupported: Option<String>,
}

/// An OpenSim model: what [`Model::from_file`] or [`Model::parse`] read from an `.osim`
/// file (OpenSim 4 layout with `JointSet` and offset frames, or OpenSim 3 layout with joints
/// inside bodies and `location_in_parent`).
#[derive(Debug, Clone)]
pub struct Model {
    pub(crate) name: String,
    pub(crate) path: PathBuf,
    pub(crate) version: Option<u32>,
    pub(crate) bodies: Vec<String>,
    pub(crate) joints: Vec<Joint>,
    pub(crate) coordinates: Vec<Coordinate>,
    pub(crate) muscles: Vec<Muscle>,
    pub(crate) paths: Vec<CompiledPath>,
    pub(crate) wrap_objects: Vec<WrapObject>,
    /// The wrap objects ready for evaluation, in [`Model::wrap_objects`] order.
    pub(crate) wraps: Vec<CompiledWrapObject>,
    pub(crate) couplers: Vec<Coupler>,
    pub(crate) notes: Vec<String>,
    pub(crate) tree: Tree,
}

impl Model {
    /// Reads and parses an `.osim` file.
    pub fn from_file(path: impl AsRef<Path>) -> Result<Model> {
        let path = path.as_ref();
        let text = std::fs::read_to_string(path).map_err(|e| OsimError::io(path, e))?;
        Model::parse(&text, path)
    }

    /// Parses the text of an `.osim` file; `path` is used in error messages only.
    pub fn parse(text: &str, path: impl AsRef<Path>) -> Result<Model> {
        crate::parse::parse_model(text, path.as_ref())
    }

    /// The model's name (`<Model name=…>`).
    pub fn name(&self) -> &str {
        &self.name
    }

    /// The file it was read from (as given).
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// The `OpenSimDocument` version (e.g. 40000), when stated.
    pub fn version(&self) -> Option<u32> {
        self.version
    }

    /// Body names; the first is ground.
    pub fn bodies(&self) -> &[String] {
        &self.bodies
    }

    /// The joints, in file order.
    pub fn joints(&self) -> &[Joint] {
        &self.joints
    }

    /// The coordinates: joint by joint in file order, each joint's in its own order. A
    /// coordinate vector given to [`MtuEvaluator::evaluate`] follows this order.
    pub fn coordinates(&self) -> &[Coordinate] {
        &self.coordinates
    }

    /// Index of a coordinate by name (`knee_angle_r`) or OpenSim path
    /// (`/jointset/knee_r/knee_angle_r`).
    pub fn coordinate_index(&self, name: &str) -> Option<usize> {
        let name = crate::xml::last_segment(name);
        self.coordinates.iter().position(|c| c.name == name)
    }

    /// Like [`Model::coordinate_index`], an error naming the coordinates when not found.
    pub fn require_coordinate(&self, name: &str) -> Result<usize> {
        self.coordinate_index(name)
            .ok_or_else(|| OsimError::UnknownCoordinate {
                path: self.path.clone(),
                name: name.to_string(),
                available: self
                    .coordinates
                    .iter()
                    .map(|c| c.name.as_str())
                    .collect::<Vec<_>>()
                    .join(", "),
            })
    }

    /// Every coordinate at its default value, in model order.
    pub fn default_coordinates(&self) -> Vec<f64> {
        self.coordinates.iter().map(|c| c.default_value).collect()
    }

    /// The muscles, in file order.
    pub fn muscles(&self) -> &[Muscle] {
        &self.muscles
    }

    /// Index of a muscle by name.
    pub fn muscle_index(&self, name: &str) -> Option<usize> {
        self.muscles.iter().position(|m| m.name == name)
    }

    /// The muscle called `name`, or an error naming a few that exist.
    pub fn muscle(&self, name: &str) -> Result<&Muscle> {
        self.require_muscle(name).map(|i| &self.muscles[i])
    }

    pub(crate) fn require_muscle(&self, name: &str) -> Result<usize> {
        self.muscle_index(name)
            .ok_or_else(|| OsimError::UnknownMuscle {
                path: self.path.clone(),
                name: name.to_string(),
                count: self.muscles.len(),
                examples: self
                    .muscles
                    .iter()
                    .take(5)
                    .map(|m| m.name.as_str())
                    .collect::<Vec<_>>()
                    .join(", "),
            })
    }

    /// The wrap objects of every body.
    pub fn wrap_objects(&self) -> &[WrapObject] {
        &self.wrap_objects
    }

    /// The muscles whose paths use wrap objects, with those objects.
    pub fn muscles_with_wrapping(&self) -> Vec<(&str, &[String])> {
        self.muscles
            .iter()
            .filter(|m| !m.wrap_objects.is_empty())
            .map(|m| (m.name.as_str(), m.wrap_objects.as_slice()))
            .collect()
    }

    /// The coordinates a `CoordinateCouplerConstraint` drives, each with the coordinate it
    /// follows: `(dependent, independent)` model indices.
    pub fn coupled_coordinates(&self) -> Vec<(usize, usize)> {
        self.couplers
            .iter()
            .map(|c| (c.dependent, c.independent))
            .collect()
    }

    /// Sets every coordinate a `CoordinateCouplerConstraint` drives from the one it follows
    /// (`q_d = s · f(q_i)`), as OpenSim's assembly does.
    pub fn apply_couplers(&self, q: &mut [f64]) {
        crate::constraint::apply(&self.couplers, q);
    }

    /// What was read but is ignored in computations (constraints, non-muscle path
    /// actuators, …), one sentence each.
    pub fn notes(&self) -> &[String] {
        &self.notes
    }

    /// The independent coordinates (model indices, in model order) a muscle's length can
    /// depend on smoothly: those of the joints between its path's bodies (path points and
    /// wrap objects) and those its moving points follow. A coordinate a
    /// `CoordinateCouplerConstraint` drives is folded into the one it follows (the moment arm
    /// about that one includes its share, as OpenSim's `computeMomentArm`), and not listed.
    /// Every other moment arm of the muscle is exactly zero (but see
    /// [`MtuEvaluator::spans`] for paths with several PathWraps).
    pub fn spanned_coordinates(&self, muscle: &str) -> Result<Vec<usize>> {
        let m = self.require_muscle(muscle)?;
        Ok((0..self.coordinates.len())
            .filter(|&c| !self.couplers.iter().any(|k| k.dependent == c))
            .filter(|&c| crate::evaluator::spans(self, &self.paths[m], c))
            .collect())
    }

    /// Prepares the evaluation of the lengths of `muscles` and of their moment arms about
    /// `coordinates` (names or OpenSim paths; either list may be empty). Fails when a name is
    /// unknown, or when a muscle's path cannot be placed (unsupported joint or path type, body not connected to
    /// ground).
    pub fn evaluator<M: AsRef<str>, C: AsRef<str>>(
        &self,
        muscles: &[M],
        coordinates: &[C],
    ) -> Result<MtuEvaluator> {
        MtuEvaluator::new(self, muscles, coordinates)
    }

    /// The names of every muscle, in model order.
    pub fn muscle_names(&self) -> Vec<&str> {
        self.muscles.iter().map(|m| m.name.as_str()).collect()
    }
}
