//! The prepared, allocation-free evaluation of musculotendon lengths and moment arms.
//!
//! Length: the path's active points, wrapped over its wrap objects as OpenSim does
//! ([`crate::wrap`]), give the current path; `l` is the sum of its straight segments plus the
//! arc lengths over the wrap surfaces.
//!
//! Moment arm about coordinate `q`: the generalised force of a unit tension, as OpenSim's
//! `computeMomentArm`, computed without any finite difference. With `e_k` the unit vector of
//! straight segment `k` of the current path, every point `j` of it (path point or tangent
//! point) is pulled by `g_j = e_j − e_{j−1}`; the tangent points are held fixed on their wrap
//! object's body (the segment over the surface transmits no force to it). A point rigidly
//! attached beyond the joint of `q` moves by `w × p + u` (the coordinate's twist, see
//! [`crate::kinematics`]), so the joint's share is `w · Σ p_j × g_j + u · Σ g_j` over the
//! points beyond it, summed body by body. A moving point adds `g_j · R_GB · ∂p_B/∂q`. For a
//! path without wrapping this is `r = −∂l/∂q` exactly. Coordinates coupled by a
//! `CoordinateCouplerConstraint` add their share weighted by OpenSim's coupling vector
//! ([`crate::constraint`]).
//!
//! Outside a coordinate's range OpenSim holds moving path points where they are at the range's
//! end (their length stops changing) but keeps the slope of their functions in the moment arm;
//! Impulso does the same, so that it matches OpenSim's `MuscleAnalysis`. Inside the range,
//! `r = −∂l/∂q` exactly.

use crate::error::{OsimError, Result};
use crate::kinematics::{Edge, JointKinematics};
use crate::model::{CompiledPath, CompiledPoint, Model, MovingPoint, PointGeometry};
use crate::spatial::{Transform, Vec3};
use crate::wrap::CompiledWrapObject;
use crate::wrap::path::{Element, PathGeometry, PreparedWrap, WrapScratch};

/// OpenSim's tolerance on a `ConditionalPathPoint` range.
const CONDITIONAL_TOLERANCE: f64 = 1e-5;

/// What a moment arm term needs from one muscle path.
#[derive(Debug, Clone)]
struct ColumnTerms {
    /// False when the path does not depend on the coordinate.
    spanned: bool,
    /// Local indices of the path's bodies that lie beyond the coordinate's joint.
    bodies: Vec<usize>,
    /// `(point, axis)` of moving-point functions of the coordinate.
    moving: Vec<(usize, usize)>,
}

/// One model coordinate's share of a moment arm column: `factor · ∂(work)/∂q_coordinate`,
/// with `factor = k_num / k_den` (`k` of a coupler, 1 when `None`).
#[derive(Debug, Clone, Copy, PartialEq)]
struct Share {
    column: usize,
    coordinate: usize,
    num: Option<usize>,
    den: Option<usize>,
}

/// The shares of every column (see [`crate::constraint`]).
fn shares(model: &Model, columns: &[usize]) -> Vec<Share> {
    let mut out = Vec::new();
    for (column, &c) in columns.iter().enumerate() {
        let own = model.couplers.iter().position(|k| k.dependent == c);
        let base = own.map_or(c, |k| model.couplers[k].independent);
        out.push(Share {
            column,
            coordinate: base,
            num: None,
            den: own,
        });
        for (k, coupler) in model.couplers.iter().enumerate() {
            if coupler.independent == base {
                out.push(Share {
                    column,
                    coordinate: coupler.dependent,
                    num: Some(k),
                    den: own,
                });
            }
        }
    }
    out
}

/// One muscle's path, with its bodies numbered locally and its moment-arm terms flattened.
#[derive(Debug, Clone)]
struct PreparedPath {
    points: Vec<CompiledPoint>,
    /// Local body index of each point.
    point_body: Vec<usize>,
    /// The PathWraps; `object` indexes the evaluator's objects.
    wraps: Vec<PreparedWrap>,
    /// Local body index of each PathWrap's object.
    wrap_body: Vec<usize>,
    /// Number of distinct bodies.
    n_bodies: usize,
    /// Per column: does the length depend on the coordinate.
    spanned: Vec<bool>,
    /// `(share, local body)`: the body lies beyond the share's joint.
    body_terms: Vec<(usize, usize)>,
    /// `(share, point, axis)`: a moving-point function of the share's coordinate.
    moving_terms: Vec<(usize, usize, usize)>,
}

/// Reusable per-frame storage, sized once.
#[derive(Debug, Clone)]
struct Scratch {
    bodies: Vec<Transform>,
    placed: Vec<Transform>,
    twists: Vec<(Vec3, Vec3)>,
    factors: Vec<f64>,
    slopes: Vec<f64>,
    positions: Vec<Vec3>,
    is_active: Vec<bool>,
    pulls: Vec<Vec3>,
    tangent_pulls: Vec<[Vec3; 2]>,
    moving_rates: Vec<[Vec3; 3]>,
    body_sums: Vec<(Vec3, Vec3)>,
    wrap: WrapScratch,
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
    /// For each edge, the `(share, model coordinate)` twists it provides.
    edge_shares: Vec<Vec<(usize, usize)>>,
    shares: Vec<Share>,
    couplers: Vec<crate::constraint::Coupler>,
    objects: Vec<CompiledWrapObject>,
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

/// True when a path's length depends smoothly on model coordinate `c`, directly or through
/// the coordinates a coupler makes follow it (see [`Model::spanned_coordinates`]).
pub(crate) fn spans(model: &Model, path: &CompiledPath, c: usize) -> bool {
    let (_, bodies) = local_bodies(model, path);
    shares(model, &[c])
        .iter()
        .any(|s| column_terms(model, path, s.coordinate, &bodies).spanned)
}

/// Local body numbering of a path: per point, per PathWrap, and the model bodies in local
/// order.
fn local_bodies(model: &Model, path: &CompiledPath) -> ((Vec<usize>, Vec<usize>), Vec<usize>) {
    let mut bodies: Vec<usize> = Vec::new();
    let mut number = |b: usize| match bodies.iter().position(|&x| x == b) {
        Some(k) => k,
        None => {
            bodies.push(b);
            bodies.len() - 1
        }
    };
    let points = path.points.iter().map(|p| number(p.body)).collect();
    let wraps = path
        .wraps
        .iter()
        .map(|w| number(model.wraps[w.object].body))
        .collect();
    ((points, wraps), bodies)
}

fn column_terms(model: &Model, path: &CompiledPath, c: usize, bodies: &[usize]) -> ColumnTerms {
    let joint = joint_of(model, c).filter(|&j| model.tree.joints[j].uses(c));
    let beyond: Vec<bool> = bodies
        .iter()
        .map(|&b| joint.is_some_and(|j| model.tree.ancestor_joints(b).contains(&j)))
        .collect();
    let rigid = beyond.iter().any(|&x| x) && beyond.iter().any(|&x| !x);
    // With several PathWraps OpenSim's unit tension is not balanced (its tangent points'
    // cached positions, see crate::wrap::path): every joint before any of the path's bodies
    // gets a share, although the length does not depend on it.
    let unbalanced = path.wraps.len() > 1 && beyond.iter().any(|&x| x);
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
        bodies: if rigid || unbalanced {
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
            let bodies = path
                .points
                .iter()
                .map(|p| p.body)
                .chain(path.wraps.iter().map(|w| model.wraps[w.object].body));
            for body in bodies {
                if !model.tree.reachable(body) {
                    return Err(unsupported(
                        m,
                        format!(
                            "body '{}' is not connected to ground by joints",
                            model.bodies[body]
                        ),
                    ));
                }
                for e in model.tree.chain(body) {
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
        let shares = shares(model, &columns);
        let mut joints = Vec::new();
        let mut edges = Vec::new();
        let mut edge_shares = Vec::new();
        for (e, edge) in model.tree.edges.iter().enumerate() {
            if !needed[e] {
                continue;
            }
            let provided = shares
                .iter()
                .enumerate()
                .filter(|(_, s)| joint_of(model, s.coordinate) == Some(edge.joint))
                .map(|(k, s)| (k, s.coordinate))
                .collect();
            joints.push(model.tree.joints[edge.joint].clone());
            edges.push(Edge {
                joint: joints.len() - 1,
                ..*edge
            });
            edge_shares.push(provided);
        }
        let mut objects: Vec<usize> = Vec::new();
        let mut paths = Vec::new();
        let (mut max_points, mut max_bodies, mut max_wraps) = (0, 0, 0);
        for &m in &muscle_indices {
            let path = &model.paths[m];
            let ((point_body, wrap_body), bodies) = local_bodies(model, path);
            let wraps = path
                .wraps
                .iter()
                .map(|w| PreparedWrap {
                    object: match objects.iter().position(|&o| o == w.object) {
                        Some(k) => k,
                        None => {
                            objects.push(w.object);
                            objects.len() - 1
                        }
                    },
                    range: w.range,
                    method: w.method,
                })
                .collect();
            let mut prepared = PreparedPath {
                points: path.points.clone(),
                point_body,
                wraps,
                wrap_body,
                n_bodies: bodies.len(),
                spanned: vec![false; columns.len()],
                body_terms: Vec::new(),
                moving_terms: Vec::new(),
            };
            for (k, share) in shares.iter().enumerate() {
                let terms = column_terms(model, path, share.coordinate, &bodies);
                prepared.spanned[share.column] |= terms.spanned;
                prepared
                    .body_terms
                    .extend(terms.bodies.iter().map(|&b| (k, b)));
                prepared
                    .moving_terms
                    .extend(terms.moving.iter().map(|&(j, a)| (k, j, a)));
            }
            max_points = max_points.max(path.points.len());
            max_bodies = max_bodies.max(bodies.len());
            max_wraps = max_wraps.max(path.wraps.len());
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
            edge_shares,
            scratch: Scratch {
                bodies: vec![Transform::IDENTITY; model.bodies.len()],
                placed: vec![Transform::IDENTITY; objects.len()],
                twists: vec![(zero, zero); shares.len()],
                factors: vec![1.0; shares.len()],
                slopes: vec![0.0; model.couplers.len()],
                positions: vec![zero; max_points],
                is_active: vec![false; max_points],
                pulls: vec![zero; max_points],
                tangent_pulls: vec![[zero; 2]; max_wraps],
                moving_rates: vec![[zero; 3]; max_points],
                body_sums: vec![(zero, zero); max_bodies],
                wrap: WrapScratch::with_capacity(max_points, max_wraps),
            },
            shares,
            couplers: model.couplers.clone(),
            objects: objects.iter().map(|&o| model.wraps[o].clone()).collect(),
            lengths: vec![0.0; paths.len()],
            moment_arms: vec![0.0; paths.len() * columns.len()],
            paths,
        })
    }

    /// Sets every coordinate a `CoordinateCouplerConstraint` drives from the one it follows,
    /// as [`Model::apply_couplers`] (for samplers that set independent coordinates only).
    pub fn apply_couplers(&self, q: &mut [f64]) {
        crate::constraint::apply(&self.couplers, q);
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
    /// otherwise its moment arm is exactly zero, except on paths with several PathWraps,
    /// where it is OpenSim's (small, spurious) value (docs/osim.md, "Conventions").
    pub fn spans(&self, muscle: usize, column: usize) -> bool {
        self.paths[muscle].spanned[column]
    }

    /// Evaluates every length and moment arm at the model coordinates `q` (radians and
    /// metres, in [`Model::coordinates`] order, e.g. from [`Model::default_coordinates`]).
    /// The coordinates a `CoordinateCouplerConstraint` drives are taken as given (see
    /// [`Model::apply_couplers`]).
    pub fn evaluate(&mut self, q: &[f64]) -> Result<MtuFrame<'_>> {
        self.check(q)?;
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

    /// The lengths of some of the muscles only (output indices `muscles`, into `lengths`, one
    /// each), at the model coordinates `q`: the other paths are not computed.
    pub fn lengths_of(&mut self, q: &[f64], muscles: &[usize], lengths: &mut [f64]) -> Result<()> {
        self.check(q)?;
        if lengths.len() != muscles.len() {
            return Err(OsimError::LengthMismatch {
                what: "output lengths".into(),
                expected: muscles.len(),
                found: lengths.len(),
            });
        }
        if let Some(&m) = muscles.iter().find(|&&m| m >= self.paths.len()) {
            return Err(OsimError::LengthMismatch {
                what: format!("muscle index {m}"),
                expected: self.paths.len(),
                found: m + 1,
            });
        }
        self.place_bodies(q);
        for (out, &m) in lengths.iter_mut().zip(muscles) {
            self.evaluate_path(m, q)?;
            *out = self.lengths[m];
        }
        Ok(())
    }

    /// Checks the size and finiteness of a coordinate vector.
    fn check(&self, q: &[f64]) -> Result<()> {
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
        Ok(())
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
            for &(share, coordinate) in &self.edge_shares[e] {
                s.twists[share] = edge.twist(joint, &motion, &pose, coordinate);
            }
        }
        for (placed, object) in s.placed.iter_mut().zip(&self.objects) {
            *placed = s.bodies[object.body].compose(&object.frame);
        }
        for (slope, coupler) in s.slopes.iter_mut().zip(&self.couplers) {
            *slope = coupler.eval(q).1;
        }
        for (factor, share) in s.factors.iter_mut().zip(&self.shares) {
            let k = |c: Option<usize>| c.map_or(1.0, |c| s.slopes[c]);
            *factor = k(share.num) / k(share.den);
        }
    }

    /// Positions (ground) and activity of the path's points at `q`, with the moving points'
    /// rates.
    fn place_points(&mut self, m: usize, q: &[f64]) {
        let path = &self.paths[m];
        let s = &mut self.scratch;
        for (j, point) in path.points.iter().enumerate() {
            let body = &s.bodies[point.body];
            s.is_active[j] = true;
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
                    s.is_active[j] = value >= range[0] - CONDITIONAL_TOLERANCE
                        && value <= range[1] + CONDITIONAL_TOLERANCE;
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
        }
    }

    fn evaluate_path(&mut self, m: usize, q: &[f64]) -> Result<()> {
        self.place_points(m, q);
        let path = &self.paths[m];
        let s = &mut self.scratch;
        let n_points = path.points.len();
        s.wrap.current.clear();
        s.wrap.current.extend(
            (0..n_points)
                .filter(|&j| s.is_active[j])
                .map(Element::Point),
        );
        if s.wrap.current.len() < 2 {
            return Err(OsimError::TooFewActivePoints {
                muscle: self.muscles[m].clone(),
                active: s.wrap.current.len(),
            });
        }
        let geometry = PathGeometry {
            positions: &s.positions[..n_points],
            active: &s.is_active[..n_points],
            wraps: &path.wraps,
            objects: &self.objects,
            placed: &s.placed,
        };
        geometry.apply(&mut s.wrap);
        let length = geometry.length(&mut s.wrap);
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
        // The pull of a unit tension on every point of the current path.
        let zero = Vec3::zeros();
        s.pulls[..n_points].fill(zero);
        s.tangent_pulls[..path.wraps.len()].fill([zero; 2]);
        let body_of = |e: Element| match e {
            Element::Point(j) => path.point_body[j],
            Element::Tangent(w, _) => path.wrap_body[w],
        };
        // As OpenSim's GeometryPath::produceForces: a segment between two points of one body
        // exerts no force; the direction is between the points as OpenSim reads them in
        // ground (see crate::wrap::path), the force acts where the point is.
        for k in 1..s.wrap.current.len() {
            let (a, b) = (s.wrap.current[k - 1], s.wrap.current[k]);
            if body_of(a) == body_of(b) {
                continue;
            }
            let d = geometry.ground(&mut s.wrap, b) - geometry.ground(&mut s.wrap, a);
            let segment = d.norm();
            if segment > 0.0 {
                let unit = d * segment.recip();
                for (e, by) in [(a, unit), (b, -unit)] {
                    match e {
                        Element::Point(j) => s.pulls[j] += by,
                        Element::Tangent(w, second) => {
                            s.tangent_pulls[w][usize::from(second)] += by;
                        }
                    }
                }
            }
        }
        s.body_sums[..path.n_bodies].fill((zero, zero));
        for &e in &s.wrap.current {
            let g = match e {
                Element::Point(j) => s.pulls[j],
                Element::Tangent(w, second) => s.tangent_pulls[w][usize::from(second)],
            };
            let sums = &mut s.body_sums[body_of(e)];
            sums.0 += g;
            sums.1 += geometry.fresh(&s.wrap, e).cross(&g);
        }
        // The generalised force of the unit tension, per column.
        let out = &mut self.moment_arms[m * n_columns..(m + 1) * n_columns];
        out.fill(0.0);
        for &(k, b) in &path.body_terms {
            let (w, u) = &s.twists[k];
            let (force, moment) = &s.body_sums[b];
            out[self.shares[k].column] += s.factors[k] * (w.dot(moment) + u.dot(force));
        }
        for &(k, j, a) in &path.moving_terms {
            if s.is_active[j] {
                out[self.shares[k].column] += s.factors[k] * s.pulls[j].dot(&s.moving_rates[j][a]);
            }
        }
        // Zeros stay +0.
        for value in out.iter_mut() {
            *value += 0.0;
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
    /// that is active only for angle in [0, 1], and `moving` runs from the rod's origin (on the
    /// axis) to a point of ground whose x follows the angle. (OpenSim 4.6 gives `moving` the
    /// lengths and moment arms asserted below; with both points on ground, its moment arm would
    /// be 0: a segment within one body exerts no force in `GeometryPath::produceForces`.)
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
          <PathPoint name="a"><socket_parent_frame>/bodyset/rod</socket_parent_frame><location>0 0 0</location></PathPoint>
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
