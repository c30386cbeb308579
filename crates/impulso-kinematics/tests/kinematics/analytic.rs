//! The spline engine on analytic functions: exactness, convergence, gradients, the set layout.

use impulso_core::ids::{DofSet, MtuSet};
use impulso_kinematics::{Axis, Clamp, EndCondition, MtuKinematics, MtuSpline, TensorSpline};
use proptest::prelude::*;

/// Values of `f` at every node of `axes`, axis 0 fastest.
fn grid(axes: &[Axis], f: &dyn Fn(&[f64]) -> f64) -> Vec<f64> {
    let total: usize = axes.iter().map(Axis::n_nodes).product();
    let mut q = vec![0.0; axes.len()];
    (0..total)
        .map(|flat| {
            let mut rest = flat;
            for (i, a) in axes.iter().enumerate() {
                q[i] = a.node(rest % a.n_nodes());
                rest /= a.n_nodes();
            }
            f(&q)
        })
        .collect()
}

/// A sum of monomials `a Π q_i^{e_i}` and its gradient.
#[derive(Debug, Clone)]
struct Poly(Vec<(f64, Vec<i32>)>);

impl Poly {
    fn value(&self, q: &[f64]) -> f64 {
        self.0
            .iter()
            .map(|(a, e)| a * q.iter().zip(e).map(|(x, &k)| x.powi(k)).product::<f64>())
            .sum()
    }
    fn derivative(&self, q: &[f64], i: usize) -> f64 {
        self.0
            .iter()
            .filter(|(_, e)| e[i] > 0)
            .map(|(a, e)| {
                let mut t = a * e[i] as f64;
                for (j, (x, &k)) in q.iter().zip(e).enumerate() {
                    t *= x.powi(if j == i { k - 1 } else { k });
                }
                t
            })
            .sum()
    }
}

fn axes_strategy(dims: usize, min_intervals: usize) -> impl Strategy<Value = Vec<Axis>> {
    prop::collection::vec((-2.0f64..0.0, 0.3f64..2.5, min_intervals..7usize), dims).prop_map(|v| {
        v.into_iter()
            .map(|(lo, w, n)| Axis::new(lo, lo + w, n).unwrap())
            .collect()
    })
}

fn poly_strategy(dims: usize, degree: i32) -> impl Strategy<Value = Poly> {
    prop::collection::vec(
        (-1.0f64..1.0, prop::collection::vec(0..=degree, dims)),
        1..5,
    )
    .prop_map(Poly)
}

fn case(min_intervals: usize, degree: i32) -> impl Strategy<Value = (Vec<Axis>, Poly, Vec<f64>)> {
    (1usize..=4).prop_flat_map(move |d| {
        (
            axes_strategy(d, min_intervals),
            poly_strategy(d, degree),
            prop::collection::vec(0.0f64..1.0, d),
        )
    })
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    /// Not-a-knot interpolation reproduces every tensor cubic, value and gradient, in 1–4 D.
    #[test]
    fn not_a_knot_reproduces_tensor_cubics((axes, poly, u) in case(3, 3)) {
        let spline = TensorSpline::interpolate(axes.clone(), &grid(&axes, &|q| poly.value(q)), EndCondition::NotAKnot).unwrap();
        let q: Vec<f64> = axes.iter().zip(&u).map(|(a, t)| a.lower() + t * (a.upper() - a.lower())).collect();
        let mut g = vec![0.0; axes.len()];
        let (v, clamped) = spline.evaluate(&q, &mut g).unwrap();
        prop_assert!(!clamped);
        prop_assert!((v - poly.value(&q)).abs() < 1e-9, "{} vs {}", v, poly.value(&q));
        for (i, gi) in g.iter().enumerate() {
            prop_assert!((gi - poly.derivative(&q, i)).abs() < 1e-8, "axis {}: {} vs {}", i, gi, poly.derivative(&q, i));
        }
    }

    /// CEINMS-RT's end conditions reproduce tensor quadratics.
    #[test]
    fn ceinms_rt_reproduces_tensor_quadratics((axes, poly, u) in case(2, 2)) {
        let spline = TensorSpline::interpolate(axes.clone(), &grid(&axes, &|q| poly.value(q)), EndCondition::CeinmsRt).unwrap();
        let q: Vec<f64> = axes.iter().zip(&u).map(|(a, t)| a.lower() + t * (a.upper() - a.lower())).collect();
        prop_assert!((spline.value(&q).unwrap() - poly.value(&q)).abs() < 1e-9);
    }

    /// The analytic gradient is the derivative of the value (central differences), for any
    /// coefficients.
    #[test]
    fn gradient_is_the_derivative(
        (axes, u) in (1usize..=4).prop_flat_map(|d| (axes_strategy(d, 1), prop::collection::vec(0.02f64..0.98, d))),
        seed in 0u64..1000,
    ) {
        let n: usize = axes.iter().map(Axis::n_coefficients).product();
        let c: Vec<f64> = (0..n).map(|i| ((i as u64 * 7919 + seed * 104729) % 1000) as f64 / 1000.0).collect();
        let spline = TensorSpline::new(axes.clone(), c).unwrap();
        let q: Vec<f64> = axes.iter().zip(&u).map(|(a, t)| a.lower() + t * (a.upper() - a.lower())).collect();
        let mut g = vec![0.0; axes.len()];
        spline.evaluate(&q, &mut g).unwrap();
        for i in 0..axes.len() {
            let e = 1e-6 * axes[i].step();
            let (mut a, mut b) = (q.clone(), q.clone());
            a[i] += e;
            b[i] -= e;
            let fd = (spline.value(&a).unwrap() - spline.value(&b).unwrap()) / (2.0 * e);
            prop_assert!((fd - g[i]).abs() < 1e-5 * (1.0 + g[i].abs()), "axis {}: fd {} analytic {}", i, fd, g[i]);
        }
    }

    /// A set evaluates each MTU exactly as its own spline, clamps and flags out-of-range
    /// angles, and batch evaluation equals frame-by-frame evaluation.
    #[test]
    fn set_matches_its_splines_and_batches(poses in prop::collection::vec(-2.5f64..2.5, 3 * 300)) {
        let set = three_mtus();
        let mut frame = set.buffer();
        let batch = set.evaluate_frames(&poses).unwrap();
        let mut expected_clamps = [0usize; 3];
        for (f, pose) in poses.chunks(3).enumerate() {
            set.evaluate(pose, &mut frame).unwrap();
            prop_assert_eq!(&batch.lengths[f * 3..f * 3 + 3], frame.lengths());
            let p = set.moment_arm_pairs().len();
            prop_assert_eq!(&batch.moment_arms[f * p..(f + 1) * p], frame.moment_arms());
            for m in 0..3 {
                let s = set.spline(m);
                let q: Vec<f64> = s.dofs.iter().map(|&d| pose[d]).collect();
                let mut g = vec![0.0; q.len()];
                let (v, clamped) = s.spline.evaluate(&q, &mut g).unwrap();
                prop_assert_eq!(v, frame.lengths()[m]);
                // A DOF is flagged when some spline clamped it (m0 and m1 have different axes
                // on DOF a, so the flag may come from the other one).
                let any = s.dofs.iter().any(|&d| frame.clamps()[d] != Clamp::Inside);
                prop_assert!(!clamped || any);
            }
            for (d, c) in frame.clamps().iter().enumerate() {
                if *c != Clamp::Inside {
                    expected_clamps[d] += 1;
                }
            }
        }
        for (count, expected) in batch.clamp_counts.iter().zip(expected_clamps) {
            prop_assert_eq!(count.total(), expected);
        }
    }
}

/// Three MTUs over DOFs a, b, c: (a), (a, c), (a, b, c), with two different axes on DOF a.
fn three_mtus() -> MtuKinematics {
    let dofs = DofSet::from_names(&["a", "b", "c"]).unwrap();
    let mtus = MtuSet::from_names(&["m0", "m1", "m2"]).unwrap();
    let a = Axis::new(-1.0, 1.0, 5).unwrap();
    let a2 = Axis::new(-2.0, 1.5, 7).unwrap();
    let b = Axis::new(-0.5, 2.0, 4).unwrap();
    let c = Axis::new(-1.5, 0.5, 6).unwrap();
    let f = |q: &[f64]| {
        0.3 + 0.05
            * q.iter()
                .enumerate()
                .map(|(i, x)| (x * (1.0 + i as f64)).sin())
                .sum::<f64>()
    };
    let spline = |axes: Vec<Axis>| {
        TensorSpline::interpolate(axes.clone(), &grid(&axes, &f), EndCondition::NotAKnot).unwrap()
    };
    let splines = vec![
        MtuSpline {
            dofs: vec![0],
            spline: spline(vec![a]).into(),
        },
        MtuSpline {
            dofs: vec![0, 2],
            spline: spline(vec![a2, c]).into(),
        },
        MtuSpline {
            dofs: vec![0, 1, 2],
            spline: spline(vec![a, b, c]).into(),
        },
    ];
    MtuKinematics::new(dofs, mtus, splines, "test").unwrap()
}

#[test]
fn error_falls_as_h4_for_values_and_h3_for_moment_arms() {
    let f = |q: &[f64]| (1.3 * q[0]).sin() * (0.7 * q[1]).cos() + 0.2 * q[1];
    let df0 = |q: &[f64]| 1.3 * (1.3 * q[0]).cos() * (0.7 * q[1]).cos();
    let errors = |n: usize| {
        let axes = vec![
            Axis::new(-1.5, 1.5, n).unwrap(),
            Axis::new(-2.0, 0.5, n).unwrap(),
        ];
        let s = TensorSpline::interpolate(
            axes,
            &grid(
                &[
                    Axis::new(-1.5, 1.5, n).unwrap(),
                    Axis::new(-2.0, 0.5, n).unwrap(),
                ],
                &f,
            ),
            EndCondition::NotAKnot,
        )
        .unwrap();
        let (mut ev, mut eg) = (0.0f64, 0.0f64);
        let mut g = [0.0; 2];
        for i in 0..=60 {
            for j in 0..=60 {
                let q = [-1.5 + 3.0 * i as f64 / 60.0, -2.0 + 2.5 * j as f64 / 60.0];
                let (v, _) = s.evaluate(&q, &mut g).unwrap();
                ev = ev.max((v - f(&q)).abs());
                eg = eg.max((g[0] - df0(&q)).abs());
            }
        }
        (ev, eg)
    };
    let (v8, g8) = errors(8);
    let (v16, g16) = errors(16);
    assert!(v8 / v16 > 12.0, "value error ratio {}", v8 / v16);
    assert!(g8 / g16 > 6.0, "gradient error ratio {}", g8 / g16);
}

#[test]
fn json_round_trip_is_exact() {
    let set = three_mtus();
    let back = MtuKinematics::from_json(&set.to_json().unwrap()).unwrap();
    let (mut f1, mut f2) = (set.buffer(), back.buffer());
    for pose in [[0.1, 0.2, -0.3], [-1.9, 1.7, 0.49]] {
        set.evaluate(&pose, &mut f1).unwrap();
        back.evaluate(&pose, &mut f2).unwrap();
        assert_eq!(f1.lengths(), f2.lengths());
        assert_eq!(f1.moment_arms(), f2.moment_arms());
    }
    assert_eq!(back.source(), "test");
    let broken = set
        .to_json()
        .unwrap()
        .replacen("\"intervals\":5", "\"intervals\":0", 1);
    assert!(
        MtuKinematics::from_json(&broken)
            .unwrap_err()
            .to_string()
            .contains("intervals")
    );
    // The serde feature: the set is serde data in the file's form, validated on reading
    // (what a subject file embeds).
    assert_eq!(serde_json::to_string(&set).unwrap(), set.to_json().unwrap());
    let read: MtuKinematics = serde_json::from_str(&set.to_json().unwrap()).unwrap();
    assert_eq!(read.to_json().unwrap(), set.to_json().unwrap());
    let err = serde_json::from_str::<MtuKinematics>(&broken).unwrap_err();
    assert!(err.to_string().contains("intervals"), "{err}");
    let other_version = set
        .to_json()
        .unwrap()
        .replacen("\"version\":1", "\"version\":2", 1);
    let err = serde_json::from_str::<MtuKinematics>(&other_version).unwrap_err();
    assert!(err.to_string().contains("version 2"), "{err}");
}

#[test]
fn bad_poses_and_buffers_are_errors() {
    let set = three_mtus();
    let mut frame = set.buffer();
    let err = set
        .evaluate(&[0.0, f64::NAN, 0.0], &mut frame)
        .unwrap_err()
        .to_string();
    assert!(err.contains("'b'"), "{err}");
    assert!(set.evaluate(&[0.0, 0.0], &mut frame).is_err());
    let err = set
        .evaluate_frames(&[0.0, 0.0, 0.0, 0.0, f64::INFINITY, 0.0])
        .unwrap_err()
        .to_string();
    assert!(err.contains("frame 1"), "{err}");
    let other = MtuKinematics::new(
        DofSet::from_names(&["a"]).unwrap(),
        MtuSet::from_names(&["x"]).unwrap(),
        vec![MtuSpline {
            dofs: vec![0],
            spline: TensorSpline::new(vec![Axis::new(0.0, 1.0, 1).unwrap()], vec![0.0; 4])
                .unwrap()
                .into(),
        }],
        "other",
    )
    .unwrap();
    assert!(set.evaluate(&[0.0; 3], &mut other.buffer()).is_err());
}
