//! # impulso-osim
//!
//! Reads OpenSim `.osim` models without OpenSim, and computes the musculotendon (MTU) lengths
//! of their muscles and the moment arms about any coordinate, exactly as OpenSim 4.6 does: on
//! gait2392 the 34 right-leg MTUs of Sartori et al. (2013) match OpenSim's `Muscle.getLength`
//! and `Muscle.computeMomentArm` to 6e-9 m in length and 1.1e-9 m in moment arm (the precision
//! the reference was printed with) over single-DOF sweeps, two grids and 10 s of real gait,
//! conditional path points switching and the spline-coupled knee included.
//!
//! ## What is read
//! * bodies, offset frames (OpenSim 4 `PhysicalOffsetFrame`s, or OpenSim 3
//!   `location_in_parent`/`orientation_in_parent` and `location`/`orientation`);
//! * joints: `CustomJoint` (a `SpatialTransform` of six `TransformAxis`), `PinJoint`,
//!   `SliderJoint`, `UniversalJoint`, `GimbalJoint`, `BallJoint`, `FreeJoint`, `PlanarJoint`,
//!   `WeldJoint`; other classes are read and refused only if a chosen path depends on them;
//! * coordinates: default value, range, `locked`, `clamped`, and the motion type OpenSim infers;
//! * the functions of the transform axes and moving points: `Constant`, `LinearFunction`,
//!   `PolynomialFunction`, `SimmSpline`, `NaturalCubicSpline`, `PiecewiseLinearFunction`,
//!   `MultiplierFunction` (what each computes, inside and outside its knots: [`function`
//!   module docs](#functions));
//! * muscles of any class (`Thelen2003Muscle`, `Millard2012EquilibriumMuscle`, …): the five
//!   parameters [`MuscleParameters`] (validated) and the `GeometryPath` of `PathPoint`,
//!   `ConditionalPathPoint` and `MovingPathPoint`s;
//! * wrap objects (`WrapCylinder`, `WrapSphere`, `WrapEllipsoid`, `WrapTorus`) and the
//!   PathWraps of each path, wrapped over exactly as OpenSim 4.6 does (`crate::wrap`: on
//!   Rajagopal2016, its scaled walking subject and RajagopalLaiUhlrich2023 every right-leg
//!   muscle, and on arm26 every muscle, matches `getLength` and `computeMomentArm` to the
//!   0.5 nm of the references at 4000 random poses and along the walk; spheres, ellipsoids
//!   and tori likewise on test models);
//! * `CoordinateCouplerConstraint`s: the coordinate a coupler drives follows the one it
//!   follows ([`Model::apply_couplers`], [`motion::Motion`]) and moment arms about that one
//!   include its share, as OpenSim's `computeMomentArm`.
//!
//! Every problem in a file is an error naming the file, line and column and the muscle, joint
//! or coordinate concerned.
//!
//! ## What is computed
//! Joint `X_FM(q)` as Simbody's function-based mobilizer: `R = R(f₁(q), a₁)·R(f₂(q), a₂)·
//! R(f₃(q), a₃)`, `p = Σ f₃₊ᵢ(q)·a₃₊ᵢ` in the parent joint frame; bodies placed from ground
//! through the joint tree ([`kinematics` notes](#kinematics)). A path's length is
//! `l = Σ |p_{k+1} − p_k|` over its consecutive *active* points in ground (a conditional point
//! is active while its coordinate is within its range ± 1e-5, a moving point is at
//! `(fx(q), fy(q), fz(q))` in its frame, its coordinate clamped to the coordinate's range as
//! OpenSim does), with the arcs over wrap surfaces where the path wraps. The moment arm is
//! computed analytically as the generalised force of a unit tension, as OpenSim's
//! `computeMomentArm` (the joint twists of the coordinate dotted with the pull of the path on
//! each body, tangent points fixed on their wrap body, plus the moving points' function
//! slopes): no finite differences; without wrapping it is `r = −∂l/∂q`, exactly zero for the
//! coordinates a path does not span ([`Model::spanned_coordinates`]; docs/osim.md has the
//! two places where OpenSim's wrapping departs from `−∂l/∂q`).
//!
//! ## API
//! * [`Model::from_file`] / [`Model::parse`]: read a model. Its [`Model::coordinates`],
//!   [`Model::muscles`] (with [`Muscle::parameters`](Muscle)), [`Model::joints`],
//!   [`Model::wrap_objects`], [`Model::muscles_with_wrapping`], [`Model::notes`].
//! * [`Model::evaluator`]`(muscles, coordinates)` → [`MtuEvaluator`], prepared once (only the
//!   joints the chosen paths need, scratch space sized), then
//!   [`MtuEvaluator::evaluate`]`(&q)` → [`MtuFrame`] with [`MtuFrame::length`]`(m)` and
//!   [`MtuFrame::moment_arm`]`(m, c)`, allocation-free. `q` holds every model coordinate in
//!   [`Model::coordinates`] order (radians, metres); start from
//!   [`Model::default_coordinates`] and set the ones you need by
//!   [`Model::coordinate_index`].
//! * [`motion::Motion`]: the poses of a motion file (`.mot`/`.sto` read by `impulso-io`), with
//!   OpenSim's degree conversion and defaults for missing coordinates;
//!   [`MtuEvaluator::evaluate_motion`] runs a whole trial.
//!
//! This API (reading a model; preparing an evaluator for chosen muscles and coordinates;
//! evaluating lengths and moment arms at chosen coordinate values) is stable: later changes
//! only add to it. [`MtuEvaluator`] is `Send + Sync` and `Clone`: clone one per thread to
//! sample in parallel.
//!
//! ## Example
//! A pendulum: a `PinJoint` about z at 1 m above ground and a muscle from ground to the
//! pendulum's tip.
//!
//! ```
//! use impulso_osim::Model;
//!
//! let osim = r#"<OpenSimDocument Version="40000"><Model name="pendulum">
//!   <Ground name="ground"/>
//!   <BodySet name="bodyset"><objects><Body name="rod"/></objects></BodySet>
//!   <JointSet name="jointset"><objects>
//!     <PinJoint name="pin">
//!       <socket_parent_frame>ground_offset</socket_parent_frame>
//!       <socket_child_frame>rod_offset</socket_child_frame>
//!       <coordinates><Coordinate name="angle"><range>-3 3</range></Coordinate></coordinates>
//!       <frames>
//!         <PhysicalOffsetFrame name="ground_offset">
//!           <socket_parent>/ground</socket_parent><translation>0 1 0</translation>
//!         </PhysicalOffsetFrame>
//!         <PhysicalOffsetFrame name="rod_offset"><socket_parent>/bodyset/rod</socket_parent>
//!         </PhysicalOffsetFrame>
//!       </frames>
//!     </PinJoint>
//!   </objects></JointSet>
//!   <ForceSet name="forceset"><objects>
//!     <Millard2012EquilibriumMuscle name="flexor">
//!       <GeometryPath name="path"><PathPointSet><objects>
//!         <PathPoint name="origin"><socket_parent_frame>/ground</socket_parent_frame>
//!           <location>1 1 0</location></PathPoint>
//!         <PathPoint name="insertion"><socket_parent_frame>/bodyset/rod</socket_parent_frame>
//!           <location>0 -1 0</location></PathPoint>
//!       </objects></PathPointSet></GeometryPath>
//!       <max_isometric_force>500</max_isometric_force>
//!       <optimal_fiber_length>0.3</optimal_fiber_length>
//!     </Millard2012EquilibriumMuscle>
//!   </objects></ForceSet>
//! </Model></OpenSimDocument>"#;
//! let model = Model::parse(osim, "pendulum.osim")?;
//! assert_eq!(model.muscle("flexor")?.parameters.max_isometric_force(), 500.0);
//!
//! let mut evaluator = model.evaluator(&["flexor"], &["angle"])?;
//! let mut q = model.default_coordinates();
//! q[model.require_coordinate("angle")?] = std::f64::consts::FRAC_PI_2; // tip at (1, 1, 0)
//! let frame = evaluator.evaluate(&q)?;
//! assert!(frame.length(0).abs() < 1e-12);
//! q[0] = 0.0; // tip at (0, 0, 0), moving along +x: l = √2 and r = −∂l/∂q = 1/√2 m
//! let frame = evaluator.evaluate(&q)?;
//! assert!((frame.length(0) - 2f64.sqrt()).abs() < 1e-12);
//! assert!((frame.moment_arm(0, 0) - 0.5f64.sqrt()).abs() < 1e-12);
//! # Ok::<(), impulso_osim::OsimError>(())
//! ```
//!
//! ## Functions
//! What OpenSim 4.6 computes (read from `OpenSim/Common/*.cpp`), and Impulso with it:
//! `SimmSpline` is the Forsythe–Malcolm–Moler cubic spline
//! ([`impulso_core::spline::EndCondition::ForsytheMalcolmMoler`]) continued *linearly* beyond
//! its end knots with the end slopes (a two-knot spline is a straight line);
//! `NaturalCubicSpline` is the same algorithm (despite the name: OpenSim's source, and OpenSim
//! 4.6 reads it as a `SimmSpline`); `PiecewiseLinearFunction` continues with its end segments'
//! slopes; `LinearFunction` is `[slope, intercept]`; `PolynomialFunction` lists coefficients
//! from the highest power; `MultiplierFunction` scales its function.
//!
//! ## Kinematics
//! A body's pose is `X_GC = X_GP·X_PF·X_FM(q)·X_CM⁻¹` (F, M: the joint frames on parent P
//! and child C; offset frames' orientations are body-fixed x-y-z sequences), or the inverse
//! relation when the tree reaches a joint from its child. A coordinate `q` of the joint moves a
//! point `p` beyond it by `w × p + u` per unit of `q`, with `w = R_GF·ω`, `u = R_GF·v − w × o_M`,
//! `ω = f₁'a₁ + f₂'R₁a₂ + f₃'R₁R₂a₃` and `v = Σ f₃₊ᵢ'a₃₊ᵢ`.
//!
//! `BallJoint` and `FreeJoint` rotations are body-fixed x-y-z angles, as OpenSim's coordinate
//! values are; Impulso's moment arms about them are `−∂l/∂q` like every other. OpenSim's
//! `computeMomentArm` reports them about the parent frame's x, y, z axes instead (Simbody's
//! generalised speeds of these joints are angular velocities, not angle rates): the two agree
//! after projecting on the angle's rotation axis (checked in the tests), and `Model::notes`
//! says when a model has such joints. Every other joint class's coordinates are their own
//! generalised speeds, and the numbers are OpenSim's.
//!
//! Sources: Delp et al. (1990) for gait2392's paths; Seth et al. (2018) and the OpenSim 4.6
//! source (`CustomJoint`, `SpatialTransform`, `GeometryPath`, `ConditionalPathPoint`,
//! `MovingPathPoint`, `SimmSpline`) and Simbody's `MobilizedBody::FunctionBased` for the
//! conventions.

#![deny(missing_docs)]

mod constraint;
pub mod curves;
pub mod error;
mod evaluator;
pub mod external_loads;
mod function;
mod kinematics;
mod model;
pub mod motion;
pub mod params;
mod parse;
mod spatial;
mod wrap;
mod xml;

pub use curves::{CurveShape, Millard2012Properties, MuscleCurves, Thelen2003Properties};
pub use error::{OsimError, Result};
pub use evaluator::{MtuEvaluator, MtuFrame};
pub use external_loads::{ExternalForce, ExternalLoads};
pub use model::{
    Coordinate, Joint, Model, MotionType, Muscle, PathPoint, PathPointKind, WrapObject,
};
pub use params::MuscleParameters;
