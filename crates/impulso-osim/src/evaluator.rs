//! The prepared, allocation-free evaluation of musculotendon lengths and moment arms.
//!
//! Length: `l = Σ |p_{k+1} − p_k|` over consecutive active path points, in ground.
//!
//! Moment arm about coordinate `q`: `r = −∂l/∂q`, exactly. With `e_k` the unit vector of
//! segment `k`, `∂l/∂q = Σ_j g_j · ∂p_j/∂q` where `g_j` is the sum of the unit vectors leaving
//! point `j` backwards and forwards (`g_j = e_{j−1} − e_j`: the pull of a unit tension). A point
//! rigidly attached beyond the joint of `q` moves by `w × p + u` (the coordinate's twist, see
//! [`crate::kinematics`]), so the joint's share is `w · Σ p_j × g_j + u · Σ g_j` over the
//! points beyond it, summed body by body. A moving point adds `g_j · R_GB · ∂p_B/∂q`. This is
//! the generalised force of a unit tension, which is how OpenSim's `computeMomentArm` works,
//! without any finite difference.
//!
//! Outside a coordinate's range OpenSim holds moving path points where they are at the range's
//! end (their length stops changing) but keeps the slope of their functions in the moment arm;
//! Impulso does the same, so that it matches OpenSim's `MuscleAnalysis`. Inside the range,
//! `r = −∂l/∂q` exactly.

use crate::error::{OsimError, Result};
use crate::kinematics::{Edge, JointKinematics};
use crate::model::{CompiledPath, CompiledPoint, Model, MovingPoint, PointGeometry};
use crate::spatial::{Transform, Vec3};

/// OpenSim's tolerance on a `ConditionalPathPoint` range.
const CONDITIONAL_TOLERANCE: f64 = 1e-5;

/// What a moment arm column needs from one muscle path.
#[derive(Debug, Clone)]
struct ColumnTerms {
    /// False when the path does not depend on the coordinate: the moment arm is exactly 0.
    spanned: bool,
    /// Local indices of the path's bodies that lie beyond the coordinate's joint.
    bodies: Vec<usize>,
    /// `(point, axis)` of moving-point functions of the coordinate.
    moving: Vec<(usize, usize)>,
}

/// One muscle's path, with its bodies numbered locally and its moment-arm terms flattened.
#[derive(Debug, Clone)]
struct PreparedPath {
    points: Vec<CompiledPoint>,
    /// Local body index of each point.
    point_body: Vec<usize>,
    /// Number of distinct bodies.
    n_bodies: usize,
    /// Per column: does the length depend on the coordinate.
    spanned: Vec<bool>,
    /// `(column, local body)`: the body lies beyond the column's joint.
    body_terms: Vec<(usize, usize)>,
    /// `(column, point, axis)`: a moving-point function of the column's coordinate.
    moving_terms: Vec<(usize, usize, usize)>,
}

/// Reusable per-frame storage, sized once.
#[derive(Debug, Clone)]
struct Scratch {
    bodies: Vec<Transform>,
    twists: Vec<(Vec3, Vec3)>,
    positions: Vec<Vec3>,
    pulls: Vec<Vec3>,
    moving_rates: Vec<[Vec3; 3]>,
    active: Vec<usize>,
    body_sums: Vec<(Vec3, Vec3)>,
}

/// Lengths and moment arms of chosen muscles about chosen coordinates, prepared once from a
/// [`Model`] (see [`Model::evaluator`]) and evaluated for any number of poses without
/// allocating.
#[derive(Debug, Clone)]
pub struct MtuEvaluator {
    muscles: Vec<String>,
    coordinates: Vec<String>,
    model_coordinates: Vec<String>,
    joints: Vec<JointKinematics>,
    /// Edges in tree order; `joint` indexes `joints`.
    edges: Vec<Edge>,
    /// For each edge, the `(column, model coordinate)` twists it provides.
    edge_columns: Vec<Vec<(usize, usize)>>,
    paths: Vec<PreparedPath>,
    scratch: Scratch,
    lengths: Vec<f64>,
    moment_arms: Vec<f64>,
}

/// Index of the joint whose coordinates include model coordinate `c`.
fn joint_of(model: &Model, c: usize) -> Option<usize> {
    let name = &model.coordinates[c].joint;
    model.joints.iter().position(|j| &j.name == name)
}

/// True when a path's length depends smoothly on model coordinate `c` (see
/// [`Model::spanned_coordinates`]).
pub(crate) fn spans(model: &Model, path: &CompiledPath, c: usize) -> bool {
    column_terms(model, path, c, &local_bodies(path).1).spanned
}

/// Local body numbering of a path: per point, and the model bodies in local order.
fn local_bodies(path: &CompiledPath) -> (Vec<usize>, Vec<usize>) {
    let mut bodies: Vec<usize> = Vec::new();
    let point_body = path
        .points
        .iter()
        .map(|p| match bodies.iter().position(|&b| b == p.body) {
            Some(k) => k,
            None => {
                bodies.push(p.body);
                bodies.len() - 1
            }
        })
        .collect();
    (point_body, bodies)
}

fn column_terms(model: &Model, path: &CompiledPath, c: usize, bodies: &[usize]) -> ColumnTerms {
    let joint = joint_of(model, c).filter(|&j| model.tree.joints[j].uses(c));
    let beyond: Vec<bool> = bodies
        .iter()
        .map(|&b| joint.is_some_and(|j| model.tree.ancestor_joints(b).contains(&j)))
        .collect();
    let point_beyond: Vec<bool> = path
        .points
        .iter()
        .map(|p| beyond[bodies.iter().position(|&b| b == p.body).unwrap_or(0)])
        .collect();
    let rigid = point_beyond.iter().any(|&x| x) && point_beyond.iter().any(|&x| !x);
    let mut moving = Vec::new();
    for (j, point) in path.points.iter().enumerate() {
        if let PointGeometry::Moving(point) = &point.geometry {
            for (k, component) in point.components.iter().enumerate() {
                if component.coordinate == Some(c) && !component.function.is_constant() {
                    moving.push((j, k));
                }
            }
        }
    }
    let spanned = rigid || !moving.is_empty();
    ColumnTerms {
        spanned,
        bodies: if rigid {
            (0..bodies.len()).filter(|&k| beyond[k]).collect()
        } else {
            Vec::new()
        },
        moving,
    }
}

impl MtuEvaluator {
    pub(crate) fn new<M: AsRef<str>, C: AsRef<str>>(
        model: &Model,
        muscles: &[M],
        coordinates: &[C],
    ) -> Result<Self> {
        let muscle_indices = muscles
            .iter()
            .map(|m| model.require_muscle(m.as_ref()))
            .collect::<Result<Vec<_>>>()?;
        let columns = coordinates
            .iter()
            .map(|c| model.require_coordinate(c.as_ref()))
            .collect::<Result<Vec<_>>>()?;
        let wrapped: Vec<usize> = muscle_indices
            .iter()
            .copied()
            .filter(|&m| !model.muscles[m].wrap_objects.is_empty())
            .collect();
        if !wrapped.is_empty() {
            let listing = wrapped
                .iter()
                .map(|&m| {
                    let muscle = &model.muscles[m];
                    format!("{} ({})", muscle.name, muscle.wrap_objects.join(", "))
                })
                .collect::<Vec<_>>()
                .join("; ");
            return Err(OsimError::WrappingNotSupported {
                path: model.path.clone(),
                listing,
                muscles: wrapped
                    .iter()
                    .map(|&m| model.muscles[m].name.clone())
                    .collect(),
            });
        }
        let unsupported = |m: usize, reason: String| OsimError::UnsupportedPath {
            path: model.path.clone(),
            muscle: model.muscles[m].name.clone(),
            reason,
        };
        // The edges every chosen path needs, in tree order.
        let mut needed = vec![false; model.tree.edges.len()];
        for &m in &muscle_indices {
            let path = &model.paths[m];
            if let Some(reason) = &path.unsupported {
                return Err(unsupported(m, reason.clone()));
            }
            for point in &path.points {
                if !model.tree.reachable(point.body) {
                    return Err(unsupported(
                        m,
                        format!(
                            "body '{}' is not connected to ground by joints",
                            model.bodies[point.body]
                        ),
                    ));
                }
                for e in model.tree.chain(point.body) {
                    let j = model.tree.edges[e].joint;
                    if let Some(class) = &model.tree.joints[j].unsupported {
                        return Err(unsupported(
                            m,
                            format!(
                                "joint '{}' is a {class}, which is not supported",
                                model.joints[j].name
                            ),
                        ));
                    }
                    needed[e] = true;
                }
            }
        }
        let mut joints = Vec::new();
        let mut edges = Vec::new();
        let mut edge_columns = Vec::new();
        for (e, edge) in model.tree.edges.iter().enumerate() {
            if !needed[e] {
                continue;
            }
            let provided = columns
                .iter()
                .enumerate()
                .filter(|&(_, &c)| joint_of(model, c) == Some(edge.joint))
                .map(|(col, &c)| (col, c))
                .collect();
            joints.push(model.tree.joints[edge.joint].clone());
            edges.push(Edge {
                joint: joints.len() - 1,
                ..*edge
            });
            edge_columns.push(provided);
        }
        let mut paths = Vec::new();
        let mut max_points = 0;
        let mut max_bodies = 0;
        for &m in &muscle_indices {
            let path = &model.paths[m];
            let (point_body, bodies) = local_bodies(path);
            let mut prepared = PreparedPath {
                points: path.points.clone(),
                point_body,
                n_bodies: bodies.len(),
                spanned: Vec::new(),
                body_terms: Vec::new(),
                moving_terms: Vec::new(),
            };
            for (column, &c) in columns.iter().enumerate() {
                let terms = column_terms(model, path, c, &bodies);
                prepared.spanned.push(terms.spanned);
                prepared
                    .body_terms
                    .extend(terms.bodies.iter().map(|&b| (column, b)));
                prepared
                    .moving_terms
                    .extend(terms.moving.iter().map(|&(j, k)| (column, j, k)));
            }
            max_points = max_points.max(path.points.len());
            max_bodies = max_bodies.max(bodies.len());
            paths.push(prepared);
        }
        let zero = Vec3::zeros();
        Ok(MtuEvaluator {
            muscles: muscle_indices
                .iter()
                .map(|&m| model.muscles[m].name.clone())
                .collect(),
            coordinates: columns
                .iter()
                .map(|&c| model.coordinates[c].name.clone())
                .collect(),
            model_coordinates: model.coordinates.iter().map(|c| c.name.clone()).collect(),
            joints,
            edges,
            edge_columns,
            scratch: Scratch {
                bodies: vec![Transform::IDENTITY; model.bodies.len()],
                twists: vec![(zero, zero); columns.len()],
                positions: vec![zero; max_points],
                pulls: vec![zero; max_points],
                moving_rates: vec![[zero; 3]; max_points],
                active: Vec::with_capacity(max_points),
                body_sums: vec![(zero, zero); max_bodies],
            },
            lengths: vec![0.0; paths.len()],
            moment_arms: vec![0.0; paths.len() * columns.len()],
            paths,
        })
    }

    /// The muscles, in output order.
    pub fn muscles(&self) -> &[String] {
        &self.muscles
    }

    /// The coordinates of the moment arms, in output order.
    pub fn coordinates(&self) -> &[String] {
        &self.coordinates
    }

    /// Number of model coordinates an input vector must have (see [`Model::coordinates`]).
    pub fn n_model_coordinates(&self) -> usize {
        self.model_coordinates.len()
    }

    /// True when the length of muscle `muscle` (output index) depends on coordinate `column`:
    /// otherwise its moment arm is exactly zero.
    pub fn spans(&self, muscle: usize, column: usize) -> bool {
        self.paths[muscle].spanned[column]
    }

    /// Evaluates every length and moment arm at the model coordinates `q` (radians and
    /// metres, in [`Model::coordinates`] order, e.g. from [`Model::default_coordinates`]).
    pub fn evaluate(&mut self, q: &[f64]) -> Result<MtuFrame<'_>> {
        if q.len() != self.model_coordinates.len() {
            return Err(OsimError::LengthMismatch {
                what: "model coordinates".into(),
                expected: self.model_coordinates.len(),
                found: q.len(),
            });
        }
        if let Some(i) = q.iter().position(|v| !v.is_finite()) {
            return Err(OsimError::NonFinite {
                what: format!("coordinate '{}'", self.model_coordinates[i]),
                value: q[i],
            });
        }
        self.place_bodies(q);
        for m in 0..self.paths.len() {
            self.evaluate_path(m, q)?;
        }
        Ok(MtuFrame {
            lengths: &self.lengths,
            moment_arms: &self.moment_arms,
            n_columns: self.coordinates.len(),
        })
    }

    /// Like [`MtuEvaluator::evaluate`], copying the results into `lengths` (one per muscle)
    /// and `moment_arms` (muscle-major: `moment_arms[m · n_coordinates + c]`).
    pub fn evaluate_into(
        &mut self,
        q: &[f64],
        lengths: &mut [f64],
        moment_arms: &mut [f64],
    ) -> Result<()> {
        let expected = (self.lengths.len(), self.moment_arms.len());
        if lengths.len() != expected.0 || moment_arms.len() != expected.1 {
            return Err(OsimError::LengthMismatch {
                what: "output lengths + moment arms".into(),
                expected: expected.0 + expected.1,
                found: lengths.len() + moment_arms.len(),
            });
        }
        let frame = self.evaluate(q)?;
        lengths.copy_from_slice(frame.lengths);
        moment_arms.copy_from_slice(frame.moment_arms);
        Ok(())
    }

    fn place_bodies(&mut self, q: &[f64]) {
        let s = &mut self.scratch;
        for (e, edge) in self.edges.iter().enumerate() {
            let joint = &self.joints[edge.joint];
            let motion = joint.motion(q);
            let pose = edge.place(joint, &motion, &mut s.bodies);
            for &(column, coordinate) in &self.edge_columns[e] {
                s.twists[column] = edge.twist(joint, &motion, &pose, coordinate);
            }
        }
    }

    fn evaluate_path(&mut self, m: usize, q: &[f64]) -> Result<()> {
        let path = &self.paths[m];
        let s = &mut self.scratch;
        s.active.clear();
        for (j, point) in path.points.iter().enumerate() {
            let body = &s.bodies[point.body];
            s.pulls[j] = Vec3::zeros();
            match &point.geometry {
                PointGeometry::Fixed(location) => {
                    s.positions[j] = body.apply(location);
                }
                PointGeometry::Conditional {
                    location,
                    coordinate,
                    range,
                } => {
                    let value = q[*coordinate];
                    if value < range[0] - CONDITIONAL_TOLERANCE
                        || value > range[1] + CONDITIONAL_TOLERANCE
                    {
                        continue;
                    }
                    s.positions[j] = body.apply(location);
                }
                PointGeometry::Moving(moving) => {
                    let MovingPoint { frame, components } = moving.as_ref();
                    let mut local = Vec3::zeros();
                    let mut rates = [0.0; 3];
                    for (k, component) in components.iter().enumerate() {
                        match component.coordinate {
                            Some(c) => {
                                let value = q[c];
                                let held = value.clamp(component.range[0], component.range[1]);
                                let (position, rate) = component.function.eval(held);
                                local[k] = position;
                                rates[k] = if held == value {
                                    rate
                                } else {
                                    component.function.eval(value).1
                                };
                            }
                            None => local[k] = component.function.eval(0.0).0,
                        }
                    }
                    s.positions[j] = body.apply(&frame.apply(&local));
                    let r_gf = body.r * frame.r;
                    for (k, (out, rate)) in s.moving_rates[j].iter_mut().zip(rates).enumerate() {
                        *out = r_gf.column(k) * rate;
                    }
                }
            }
            s.active.push(j);
        }
        if s.active.len() < 2 {
            return Err(OsimError::TooFewActivePoints {
                muscle: self.muscles[m].clone(),
                active: s.active.len(),
            });
        }
        let mut length = 0.0;
        for k in 1..s.active.len() {
            let (a, b) = (s.active[k - 1], s.active[k]);
            let d = s.positions[b] - s.positions[a];
            let segment = d.norm();
            length += segment;
            if segment > 0.0 {
                let unit = d * segment.recip();
                s.pulls[a] -= unit;
                s.pulls[b] += unit;
            }
        }
        if !length.is_finite() {
            return Err(OsimError::NonFinite {
                what: format!("the length of muscle '{}'", self.muscles[m]),
                value: length,
            });
        }
        self.lengths[m] = length;
        let n_columns = path.spanned.len();
        if n_columns == 0 {
            return Ok(());
        }
        for sums in &mut s.body_sums[..path.n_bodies] {
            *sums = (Vec3::zeros(), Vec3::zeros());
        }
        for &j in &s.active {
            let sums = &mut s.body_sums[path.point_body[j]];
            sums.0 += s.pulls[j];
            sums.1 += s.positions[j].cross(&s.pulls[j]);
        }
        // ∂l/∂q per column, then r = −∂l/∂q (written 0 − x so that zeros stay +0).
        let out = &mut self.moment_arms[m * n_columns..(m + 1) * n_columns];
        out.fill(0.0);
        for &(column, b) in &path.body_terms {
            let (w, u) = &s.twists[column];
            let (force, moment) = &s.body_sums[b];
            out[column] += w.dot(moment) + u.dot(force);
        }
        for &(column, j, k) in &path.moving_terms {
            out[column] += s.pulls[j].dot(&s.moving_rates[j][k]);
        }
        for value in out.iter_mut() {
            *value = 0.0 - *value;
        }
        if let Some(c) = out.iter().position(|v| !v.is_finite()) {
            return Err(OsimError::NonFinite {
                what: format!(
                    "the moment arm of muscle '{}' about '{}'",
                    self.muscles[m], self.coordinates[c]
                ),
                value: out[c],
            });
        }
        Ok(())
    }
}

/// The results of one [`MtuEvaluator::evaluate`]: borrowed from the evaluator until the next
/// call.
#[derive(Debug, Clone, Copy)]
pub struct MtuFrame<'a> {
    lengths: &'a [f64],
    moment_arms: &'a [f64],
    n_columns: usize,
}

impl<'a> MtuFrame<'a> {
    /// Musculotendon lengths, m, one per muscle in [`MtuEvaluator::muscles`] order.
    pub fn lengths(&self) -> &'a [f64] {
        self.lengths
    }

    /// The length of muscle `m`, m.
    pub fn length(&self, m: usize) -> f64 {
        self.lengths[m]
    }

    /// All moment arms, m, muscle-major (`[m · n_coordinates + c]`).
    pub fn moment_arms(&self) -> &'a [f64] {
        self.moment_arms
    }

    /// The moment arms of muscle `m` about every chosen coordinate, m.
    pub fn moment_arms_of(&self, m: usize) -> &'a [f64] {
        &self.moment_arms[m * self.n_columns..(m + 1) * self.n_columns]
    }

    /// The moment arm of muscle `m` about chosen coordinate `c` (`r = −∂l/∂q`), m (or m/m for
    /// a translational coordinate).
    pub fn moment_arm(&self, m: usize, c: usize) -> f64 {
        self.moment_arms[m * self.n_columns + c]
    }
}

#[cfg(test)]
mod tests {
    use crate::{Model, OsimError};

    /// A pin joint about z through the origin; `m` runs from ground to the rod through a point
    /// that is active only for angle in [0, 1], and `moving` ends on a point whose x follows the
    /// angle.
    const MODEL: &str = r#"<OpenSimDocument Version="40000"><Model name="m"><Ground name="ground"/>
      <BodySet name="bodyset"><objects><Body name="rod"/></objects></BodySet>
      <JointSet name="jointset"><objects><PinJoint name="pin">
        <socket_parent_frame>/ground</socket_parent_frame><socket_child_frame>/bodyset/rod</socket_child_frame>
        <coordinates><Coordinate name="angle"><range>-2 2</range></Coordinate></coordinates>
      </PinJoint></objects></JointSet>
      <ForceSet name="forceset"><objects>
        <Thelen2003Muscle name="m"><GeometryPath name="path"><PathPointSet><objects>
          <PathPoint name="a"><socket_parent_frame>/ground</socket_parent_frame><location>1 0 0</location></PathPoint>
          <ConditionalPathPoint name="b"><socket_parent_frame>/ground</socket_parent_frame>
            <location>1 1 0</location><socket_coordinate>/jointset/pin/angle</socket_coordinate>
            <range>0 1</range></ConditionalPathPoint>
          <PathPoint name="c"><socket_parent_frame>/bodyset/rod</socket_parent_frame><location>0 1 0</location></PathPoint>
        </objects></PathPointSet></GeometryPath></Thelen2003Muscle>
        <Thelen2003Muscle name="lonely"><GeometryPath name="path"><PathPointSet><objects>
          <ConditionalPathPoint name="b"><socket_parent_frame>/ground</socket_parent_frame>
            <location>1 1 0</location><socket_coordinate>angle</socket_coordinate>
            <range>0 1</range></ConditionalPathPoint>
          <PathPoint name="c"><socket_parent_frame>/bodyset/rod</socket_parent_frame><location>0 1 0</location></PathPoint>
        </objects></PathPointSet></GeometryPath></Thelen2003Muscle>
        <Thelen2003Muscle name="moving"><GeometryPath name="path"><PathPointSet><objects>
          <PathPoint name="a"><socket_parent_frame>/ground</socket_parent_frame><location>0 0 0</location></PathPoint>
          <MovingPathPoint name="d"><socket_parent_frame>/ground</socket_parent_frame>
            <socket_x_coordinate>/jointset/pin/angle</socket_x_coordinate>
            <x_location><LinearFunction><coefficients>2 3</coefficients></LinearFunction></x_location>
          </MovingPathPoint>
        </objects></PathPointSet></GeometryPath></Thelen2003Muscle>
      </objects></ForceSet></Model></OpenSimDocument>"#;

    #[test]
    fn conditional_points_switch_with_opensim_tolerance() {
        let model = Model::parse(MODEL, "m.osim").unwrap();
        let mut eval = model.evaluator(&["m"], &["angle"]).unwrap();
        // angle 0.5: a → b → c; the rod tip c = (−sin, cos).
        let (s, c) = 0.5f64.sin_cos();
        let via = ((1.0 + s).powi(2) + (1.0 - c).powi(2)).sqrt();
        let frame = eval.evaluate(&[0.5]).unwrap();
        assert!((frame.length(0) - (1.0 + via)).abs() < 1e-14);
        // Just outside the range, within OpenSim's 1e-5: still active.
        let frame = eval.evaluate(&[1.0 + 0.9e-5]).unwrap();
        assert!(frame.length(0) > 1.9);
        // Beyond: a → c directly.
        let (s, c) = 1.5f64.sin_cos();
        let direct = ((1.0 + s).powi(2) + c * c).sqrt();
        let frame = eval.evaluate(&[1.5]).unwrap();
        assert!((frame.length(0) - direct).abs() < 1e-14);
        let mut lonely = model.evaluator(&["lonely"], &[] as &[&str]).unwrap();
        assert!(matches!(
            lonely.evaluate(&[1.5]),
            Err(OsimError::TooFewActivePoints { active: 1, .. })
        ));
    }

    #[test]
    fn moving_points_hold_their_place_beyond_the_range_but_keep_their_slope() {
        let model = Model::parse(MODEL, "m.osim").unwrap();
        let mut eval = model.evaluator(&["moving"], &["angle"]).unwrap();
        assert!(eval.spans(0, 0));
        let frame = eval.evaluate(&[0.5]).unwrap();
        assert_eq!((frame.length(0), frame.moment_arm(0, 0)), (4.0, -2.0));
        // angle 3 is beyond the range [-2, 2]: x is held at 2·2 + 3 = 7, the slope stays 2.
        let frame = eval.evaluate(&[3.0]).unwrap();
        assert_eq!((frame.length(0), frame.moment_arm(0, 0)), (7.0, -2.0));
        let mut out = (vec![0.0; 1], vec![0.0; 1]);
        eval.evaluate_into(&[0.5], &mut out.0, &mut out.1).unwrap();
        assert_eq!(out, (vec![4.0], vec![-2.0]));
        assert!(eval.evaluate_into(&[0.5], &mut [], &mut out.1).is_err());
        assert_eq!(model.spanned_coordinates("moving").unwrap(), vec![0]);
    }
}
