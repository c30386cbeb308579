//! The joint tree: OpenSim joints as six function-driven axes, body poses in ground, and the
//! twist each coordinate imparts (the columns of the kinematic Jacobian).
//!
//! Every supported joint class is expressed as OpenSim's `CustomJoint`/`SpatialTransform`,
//! which Simbody evaluates as (`MobilizedBody::FunctionBased`, `calcMobilizerTransformFromQ`):
//!
//! ```text
//! R_FM = R(θ₁, a₁) · R(θ₂, a₂) · R(θ₃, a₃),   θᵢ = fᵢ(q)   (rotation1..3, unit axes in F)
//! p_FM = s₄·a₄ + s₅·a₅ + s₆·a₆,              sᵢ = fᵢ(q)   (translation1..3, axes in F)
//! ```
//!
//! with F the joint frame on the parent and M the joint frame on the child. A body's pose in
//! ground follows from the tree: `X_GC = X_GP · X_PF · X_FM(q) · X_CM⁻¹`, or, when the tree
//! reaches the joint from its child side (a reversed joint), `X_GP = X_GC · X_CM · X_FM⁻¹ · X_PF⁻¹`.
//!
//! The derivative of `R_FM` with respect to a coordinate `q` is `[ω]× R_FM` with
//! `ω = θ₁'·a₁ + θ₂'·R₁a₂ + θ₃'·R₁R₂a₃` (in F), and that of `p_FM` is `v = Σ sᵢ'·aᵢ`. A point
//! rigidly attached beyond the joint then moves, per unit of `q`, by `w × p + u` in ground,
//! with `w = R_GF·ω` and `u = R_GF·v − w × o_M` (`o_M` the origin of M in ground): the twist
//! of the coordinate. On the near side of a reversed joint the twist changes sign.

use crate::function::Function;
use crate::spatial::{Transform, Vec3, rotation_about};

/// One of the six axes of a spatial transform: a unit direction, and the function of one
/// coordinate that gives the angle (rotations) or the displacement (translations).
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct AxisMotion {
    /// Unit direction, in the joint's parent frame F.
    pub axis: Vec3,
    /// Model index of the coordinate the function reads; `None` for a constant axis.
    pub coordinate: Option<usize>,
    /// Angle (rad) or displacement (m) as a function of the coordinate.
    pub function: Function,
}

impl AxisMotion {
    /// An axis that never moves.
    pub fn fixed(axis: Vec3) -> AxisMotion {
        AxisMotion {
            axis,
            coordinate: None,
            function: Function::Constant(0.0),
        }
    }

    /// An axis moved one-to-one by a coordinate.
    pub fn driven(axis: Vec3, coordinate: usize) -> AxisMotion {
        AxisMotion {
            axis,
            coordinate: Some(coordinate),
            function: Function::Linear {
                slope: 1.0,
                intercept: 0.0,
            },
        }
    }

    /// Value and derivative with respect to the axis' coordinate.
    #[inline]
    fn eval(&self, q: &[f64]) -> (f64, f64) {
        match self.coordinate {
            Some(c) => self.function.eval(q[c]),
            None => (self.function.eval(0.0).0, 0.0),
        }
    }
}

/// A joint reduced to its kinematics.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct JointKinematics {
    /// Body of the parent frame.
    pub parent_body: usize,
    /// Pose of the parent joint frame F in its body.
    pub parent_offset: Transform,
    /// Body of the child frame.
    pub child_body: usize,
    /// Pose of the child joint frame M in its body.
    pub child_offset: Transform,
    /// rotation1..3.
    pub rotations: [AxisMotion; 3],
    /// translation1..3.
    pub translations: [AxisMotion; 3],
    /// `Some(class)` when the joint class is not supported: bodies beyond it cannot be placed.
    pub unsupported: Option<String>,
}

/// The joint transform and what its derivatives need.
pub(crate) struct JointMotion {
    /// `X_FM`.
    pub x_fm: Transform,
    /// `a₁, R₁a₂, R₁R₂a₃` in F.
    rotation_axes: [Vec3; 3],
    /// `θᵢ'`.
    rotation_rates: [f64; 3],
    /// `sᵢ'`.
    translation_rates: [f64; 3],
}

impl JointKinematics {
    /// `X_FM` at `q` and the pieces of its derivatives.
    #[inline]
    pub fn motion(&self, q: &[f64]) -> JointMotion {
        let mut rotation_rates = [0.0; 3];
        let mut matrices = [nalgebra::Matrix3::identity(); 3];
        for (i, axis) in self.rotations.iter().enumerate() {
            let (angle, rate) = axis.eval(q);
            rotation_rates[i] = rate;
            matrices[i] = rotation_about(&axis.axis, angle);
        }
        let r12 = matrices[0] * matrices[1];
        let r = r12 * matrices[2];
        let mut p = Vec3::zeros();
        let mut translation_rates = [0.0; 3];
        for (i, axis) in self.translations.iter().enumerate() {
            let (s, rate) = axis.eval(q);
            translation_rates[i] = rate;
            p += axis.axis * s;
        }
        JointMotion {
            x_fm: Transform { r, p },
            rotation_axes: [
                self.rotations[0].axis,
                matrices[0] * self.rotations[1].axis,
                r12 * self.rotations[2].axis,
            ],
            rotation_rates,
            translation_rates,
        }
    }

    /// `(ω, v)` in F: the rates of change of `X_FM` with respect to coordinate `coordinate`.
    #[inline]
    pub fn rates(&self, motion: &JointMotion, coordinate: usize) -> (Vec3, Vec3) {
        let mut omega = Vec3::zeros();
        let mut velocity = Vec3::zeros();
        for i in 0..3 {
            if self.rotations[i].coordinate == Some(coordinate) {
                omega += motion.rotation_axes[i] * motion.rotation_rates[i];
            }
            if self.translations[i].coordinate == Some(coordinate) {
                velocity += self.translations[i].axis * motion.translation_rates[i];
            }
        }
        (omega, velocity)
    }

    /// True when the joint's transform reads `coordinate`.
    pub fn uses(&self, coordinate: usize) -> bool {
        self.rotations
            .iter()
            .chain(&self.translations)
            .any(|a| a.coordinate == Some(coordinate) && !a.function.is_constant())
    }
}

/// A joint as the tree traverses it: from `inboard` (nearer ground) to `outboard`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) struct Edge {
    /// Index of the joint.
    pub joint: usize,
    /// True when the tree reaches the joint from its child side.
    pub reversed: bool,
    /// The body nearer to ground.
    pub inboard: usize,
    /// The body this edge places.
    pub outboard: usize,
}

/// Poses in ground of the two joint frames, as one edge places them.
pub(crate) struct EdgePose {
    /// `X_GF`.
    pub x_gf: Transform,
    /// `X_GM`.
    pub x_gm: Transform,
}

impl Edge {
    /// Places the outboard body from the inboard one; returns the poses of F and M in ground.
    #[inline]
    pub fn place(
        &self,
        joint: &JointKinematics,
        motion: &JointMotion,
        bodies: &mut [Transform],
    ) -> EdgePose {
        let inboard = bodies[self.inboard];
        if self.reversed {
            let x_gm = inboard.compose(&joint.child_offset);
            let x_gf = x_gm.compose(&motion.x_fm.inverse());
            bodies[self.outboard] = x_gf.compose(&joint.parent_offset.inverse());
            EdgePose { x_gf, x_gm }
        } else {
            let x_gf = inboard.compose(&joint.parent_offset);
            let x_gm = x_gf.compose(&motion.x_fm);
            bodies[self.outboard] = x_gm.compose(&joint.child_offset.inverse());
            EdgePose { x_gf, x_gm }
        }
    }

    /// The twist `(w, u)` in ground of coordinate `coordinate` for points beyond this edge:
    /// such a point `p` moves by `w × p + u` per unit of the coordinate.
    #[inline]
    pub fn twist(
        &self,
        joint: &JointKinematics,
        motion: &JointMotion,
        pose: &EdgePose,
        coordinate: usize,
    ) -> (Vec3, Vec3) {
        let (omega, velocity) = joint.rates(motion, coordinate);
        let w = pose.x_gf.r * omega;
        let u = pose.x_gf.r * velocity - w.cross(&pose.x_gm.p);
        if self.reversed { (-w, -u) } else { (w, u) }
    }
}

/// The joint tree of a model.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Tree {
    /// The joints, in model order.
    pub joints: Vec<JointKinematics>,
    /// Edges in an order where every inboard body is placed before its outboard body.
    pub edges: Vec<Edge>,
    /// For each body, the edge that places it (`None` for ground and unreachable bodies).
    pub body_edge: Vec<Option<usize>>,
}

/// Why a tree could not be built.
#[derive(Debug, Clone, PartialEq)]
pub(crate) enum TreeError {
    /// A joint whose two frames are on the same body.
    SelfLoop(usize),
    /// A joint between two bodies that other joints already connect.
    ClosesLoop(usize),
}

impl Tree {
    /// Builds the tree from ground (body 0) outwards, taking joints parent → child when
    /// possible and child → parent (reversed) otherwise.
    pub fn build(joints: Vec<JointKinematics>, n_bodies: usize) -> Result<Tree, TreeError> {
        let mut body_edge = vec![None; n_bodies];
        let mut placed = vec![false; n_bodies];
        placed[0] = true;
        let mut used = vec![false; joints.len()];
        let mut edges = Vec::new();
        for (j, joint) in joints.iter().enumerate() {
            if joint.parent_body == joint.child_body {
                return Err(TreeError::SelfLoop(j));
            }
        }
        loop {
            let mut progress = false;
            for (j, joint) in joints.iter().enumerate() {
                if used[j] {
                    continue;
                }
                let (p, c) = (joint.parent_body, joint.child_body);
                let edge = match (placed[p], placed[c]) {
                    (true, true) => return Err(TreeError::ClosesLoop(j)),
                    (true, false) => Edge {
                        joint: j,
                        reversed: false,
                        inboard: p,
                        outboard: c,
                    },
                    (false, true) => Edge {
                        joint: j,
                        reversed: true,
                        inboard: c,
                        outboard: p,
                    },
                    (false, false) => continue,
                };
                used[j] = true;
                placed[edge.outboard] = true;
                body_edge[edge.outboard] = Some(edges.len());
                edges.push(edge);
                progress = true;
            }
            if !progress {
                break;
            }
        }
        Ok(Tree {
            joints,
            edges,
            body_edge,
        })
    }

    /// True when the body can be placed from ground.
    pub fn reachable(&self, body: usize) -> bool {
        body == 0 || self.body_edge[body].is_some()
    }

    /// The edges from ground to `body`, nearest to ground first.
    pub fn chain(&self, body: usize) -> Vec<usize> {
        let mut chain = Vec::new();
        let mut b = body;
        while let Some(e) = self.body_edge.get(b).copied().flatten() {
            chain.push(e);
            b = self.edges[e].inboard;
        }
        chain.reverse();
        chain
    }

    /// The joints between ground and `body`.
    pub fn ancestor_joints(&self, body: usize) -> Vec<usize> {
        self.chain(body)
            .iter()
            .map(|&e| self.edges[e].joint)
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    fn pin(parent: usize, child: usize, coordinate: usize, offset: [f64; 3]) -> JointKinematics {
        JointKinematics {
            parent_body: parent,
            parent_offset: Transform::from_xyz([0.0; 3], offset),
            child_body: child,
            child_offset: Transform::IDENTITY,
            rotations: [
                AxisMotion::driven(Vec3::z(), coordinate),
                AxisMotion::fixed(Vec3::x()),
                AxisMotion::fixed(Vec3::y()),
            ],
            translations: [
                AxisMotion::fixed(Vec3::x()),
                AxisMotion::fixed(Vec3::y()),
                AxisMotion::fixed(Vec3::z()),
            ],
            unsupported: None,
        }
    }

    /// Places every body; returns the poses.
    fn place_all(tree: &Tree, q: &[f64]) -> Vec<Transform> {
        let mut bodies = vec![Transform::IDENTITY; tree.body_edge.len()];
        for edge in &tree.edges {
            let joint = &tree.joints[edge.joint];
            edge.place(joint, &joint.motion(q), &mut bodies);
        }
        bodies
    }

    #[test]
    fn double_pendulum_twists_match_finite_differences() {
        // ground -0-> body 1 -1-> body 2, joint 1 given reversed in the file (child = body 1).
        let mut j1 = pin(2, 1, 1, [0.0, -1.0, 0.0]);
        j1.child_offset = Transform::from_xyz([0.0, 0.0, 0.2], [0.1, 0.0, 0.0]);
        let tree = Tree::build(vec![pin(0, 1, 0, [0.0, 2.0, 0.0]), j1], 3).unwrap();
        assert!(tree.edges[1].reversed);
        let q = [0.3, -0.7];
        let point_in_2 = Vec3::new(0.2, -0.5, 0.1);
        let bodies = place_all(&tree, &q);
        let p = bodies[2].apply(&point_in_2);
        for c in 0..2 {
            let mut bodies = vec![Transform::IDENTITY; 3];
            let mut twist = (Vec3::zeros(), Vec3::zeros());
            for edge in &tree.edges {
                let joint = &tree.joints[edge.joint];
                let motion = joint.motion(&q);
                let pose = edge.place(joint, &motion, &mut bodies);
                if joint.uses(c) {
                    twist = edge.twist(joint, &motion, &pose, c);
                }
            }
            let analytic = twist.0.cross(&p) + twist.1;
            let h = 1e-6;
            let mut qp = q;
            let mut qm = q;
            qp[c] += h;
            qm[c] -= h;
            let numeric = (place_all(&tree, &qp)[2].apply(&point_in_2)
                - place_all(&tree, &qm)[2].apply(&point_in_2))
                / (2.0 * h);
            assert_relative_eq!(analytic, numeric, epsilon = 1e-9);
        }
        assert_eq!(tree.chain(2), vec![0, 1]);
        assert_eq!(tree.ancestor_joints(2), vec![0, 1]);
    }

    #[test]
    fn loops_are_reported() {
        let tree = Tree::build(vec![pin(0, 1, 0, [0.0; 3]), pin(1, 0, 1, [0.0; 3])], 2);
        assert_eq!(tree.unwrap_err(), TreeError::ClosesLoop(1));
        let tree = Tree::build(vec![pin(1, 1, 0, [0.0; 3])], 2);
        assert_eq!(tree.unwrap_err(), TreeError::SelfLoop(0));
        let tree = Tree::build(vec![pin(2, 1, 0, [0.0; 3])], 3).unwrap();
        assert!(!tree.reachable(1) && tree.reachable(0));
    }
}
