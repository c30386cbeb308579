//! The SIMD kernel of `MtuKinematics::evaluate` against the scalar reference
//! (`evaluate_scalar`): random splines of 1 to 4 axes, random coefficients and poses (inside
//! and beyond the bounds). The two differ by the order of their sums only, so every length and
//! moment arm agrees within 1e-12 of its scale `max |c| · Π Σ |B|` (the largest the sum of the
//! terms' magnitudes can be), computed here from the bases alone.

use impulso_core::ids::{DofSet, MtuSet};
use impulso_kinematics::{Axis, MtuKinematics, MtuSpline, TensorSpline};
use proptest::prelude::*;

/// One MTU: its DOFs (distinct, of 4) and per axis `(lower, width, intervals)`.
type Layout = (Vec<usize>, Vec<(f64, f64, usize)>);

fn mtu_strategy() -> impl Strategy<Value = Layout> {
    (1usize..=4)
        .prop_flat_map(|dims| {
            (
                Just(dims),
                prop::sample::subsequence((0..4).collect::<Vec<_>>(), dims),
                prop::collection::vec((-2.0f64..0.5, 0.3f64..3.0, 1usize..9), dims),
            )
        })
        .prop_map(|(_, dofs, axes)| (dofs, axes))
}

fn set_of(mtus: &[Layout], coefficients: &[f64]) -> MtuKinematics {
    let dofs = DofSet::from_names(&["q0", "q1", "q2", "q3"]).unwrap();
    let names: Vec<String> = (0..mtus.len()).map(|m| format!("m{m}")).collect();
    let names: Vec<&str> = names.iter().map(String::as_str).collect();
    let mut used = 0;
    let splines = mtus
        .iter()
        .map(|(dofs, axes)| {
            let axes: Vec<Axis> = axes
                .iter()
                .map(|&(lo, w, n)| Axis::new(lo, lo + w, n).unwrap())
                .collect();
            let n: usize = axes.iter().map(Axis::n_coefficients).product();
            let c = (0..n)
                .map(|k| coefficients[(used + k) % coefficients.len()])
                .collect();
            used += n;
            MtuSpline {
                dofs: dofs.clone(),
                spline: TensorSpline::new(axes, c).unwrap().into(),
            }
        })
        .collect();
    MtuKinematics::new(dofs, MtuSet::from_names(&names).unwrap(), splines, "lanes").unwrap()
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    #[test]
    fn lanes_equal_the_scalar_kernel(
        mtus in prop::collection::vec(mtu_strategy(), 1..7),
        coefficients in prop::collection::vec(-1.0f64..1.0, 64..256),
        poses in prop::collection::vec(-3.0f64..3.0, 4 * 20),
    ) {
        check_against_scalar(&mtus, &coefficients, &poses)?;
    }

    /// MTUs whose splines share all their axes, as a fitted set's do (14 of gait2392's 18 3-D
    /// splines): evaluated four at a time, one MTU per lane; each layout repeated 1 to 9 times
    /// (full groups, a last group of three, left-overs one by one), in shuffled order.
    #[test]
    fn mtus_in_lanes_equal_the_scalar_kernel(
        layouts in prop::collection::vec((mtu_strategy(), 1usize..10), 1..4),
        seed in any::<u64>(),
        coefficients in prop::collection::vec(-1.0f64..1.0, 64..256),
        poses in prop::collection::vec(-3.0f64..3.0, 4 * 10),
    ) {
        let mut mtus: Vec<Layout> = layouts
            .iter()
            .flat_map(|(layout, n)| std::iter::repeat_n(layout.clone(), *n))
            .collect();
        // A fixed permutation from the seed: the members of a group are not adjacent.
        let n = mtus.len();
        for i in (1..n).rev() {
            let j = (seed.wrapping_mul(6364136223846793005).wrapping_add(i as u64) >> 33) as usize % (i + 1);
            mtus.swap(i, j);
        }
        check_against_scalar(&mtus, &coefficients, &poses)?;
    }
}

/// `MtuKinematics::evaluate` against `evaluate_scalar` on `mtus` at `poses` (4 DOFs each).
fn check_against_scalar(
    mtus: &[Layout],
    coefficients: &[f64],
    poses: &[f64],
) -> Result<(), TestCaseError> {
    {
        let set = set_of(mtus, coefficients);
        let (mut lanes, mut scalar) = (set.buffer(), set.buffer());
        let largest = coefficients.iter().fold(0.0f64, |m, c| m.max(c.abs()));
        for pose in poses.chunks(4) {
            set.evaluate(pose, &mut lanes).unwrap();
            set.evaluate_scalar(pose, &mut scalar).unwrap();
            prop_assert_eq!(lanes.clamps(), scalar.clamps());
            let mut pair = 0;
            for m in 0..mtus.len() {
                let s = set.spline(m);
                let axes = s.spline.pieces()[0].axes();
                let bases: Vec<_> = s
                    .dofs
                    .iter()
                    .zip(axes)
                    .map(|(&d, a)| a.basis(pose[d]))
                    .collect();
                let sum = |w: &[f64; 4]| w.iter().map(|x| x.abs()).sum::<f64>();
                let values: f64 = bases.iter().map(|b| sum(&b.value)).product();
                let scale = largest * values;
                let (a, b) = (lanes.lengths()[m], scalar.lengths()[m]);
                prop_assert!((a - b).abs() <= 1e-12 * scale, "MTU {m} length {a} vs {b}");
                for (i, basis) in bases.iter().enumerate() {
                    let scale = largest * values / sum(&basis.value) * sum(&basis.slope);
                    let (a, b) = (lanes.moment_arms()[pair], scalar.moment_arms()[pair]);
                    prop_assert!(
                        (a - b).abs() <= 1e-12 * scale,
                        "MTU {m} moment arm {i}: {a} vs {b} (scale {scale})"
                    );
                    pair += 1;
                }
            }
        }
    }
    Ok(())
}
