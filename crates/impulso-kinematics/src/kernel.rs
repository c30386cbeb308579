//! The evaluation kernel: value and gradient of a tensor-product spline from per-axis bases.
//!
//! With four non-zero basis functions per axis, a `D`-dimensional spline is a sum of `4^D`
//! terms `c_k Π_i B_{k_i}(q_i)`. The kernel contracts one axis at a time, from axis 0 (whose
//! coefficients are contiguous) outwards, carrying the value and the partial derivatives of the
//! axes already contracted: about `(D + 1)·4^D` multiply–adds for the value and all `D`
//! derivatives, against `D·4^D` for evaluating the derivatives one by one.

use crate::axis::Basis;

/// Contracts axis 0: `[Σ c_j B_j, Σ c_j B'_j]` over the four coefficients at `base`.
#[inline(always)]
fn level1(c: &[f64], base: usize, _strides: &[usize; 4], b: &[&Basis; 4]) -> [f64; 2] {
    let row = &c[base..base + 4];
    let (w, d) = (&b[0].value, &b[0].slope);
    [
        row[0] * w[0] + row[1] * w[1] + row[2] * w[2] + row[3] * w[3],
        row[0] * d[0] + row[1] * d[1] + row[2] * d[2] + row[3] * d[3],
    ]
}

/// Defines the contraction of `$d` axes from that of `$d − 1`: along axis `$d − 1` the inner
/// value and derivatives are weighted by `B`, and the inner value by `B'` gives the new
/// derivative.
macro_rules! level {
    ($name:ident, $inner:ident, $d:literal) => {
        #[inline(always)]
        fn $name(c: &[f64], base: usize, strides: &[usize; 4], b: &[&Basis; 4]) -> [f64; $d + 1] {
            let axis = b[$d - 1];
            let mut acc = [0.0; $d + 1];
            for j in 0..4 {
                let inner = $inner(c, base + j * strides[$d - 1], strides, b);
                let w = axis.value[j];
                for i in 0..$d {
                    acc[i] += w * inner[i];
                }
                acc[$d] += axis.slope[j] * inner[0];
            }
            acc
        }
    };
}

level!(level2, level1, 2);
level!(level3, level2, 3);
level!(level4, level3, 4);

/// The value of a spline of `dims` (1 to 4) axes and its derivative along each axis, written
/// to `gradient[..dims]`. `base` is the index of the coefficient at the first non-zero basis
/// function of every axis, `strides[i]` the distance between neighbouring coefficients along
/// axis `i` (`strides[0] == 1`), `bases[i]` the basis of axis `i` (entries beyond `dims` are
/// ignored).
#[inline]
pub(crate) fn value_and_gradient(
    dims: usize,
    c: &[f64],
    base: usize,
    strides: &[usize; 4],
    bases: &[&Basis; 4],
    gradient: &mut [f64],
) -> f64 {
    fn split<const N: usize>(r: [f64; N], gradient: &mut [f64]) -> f64 {
        gradient[..N - 1].copy_from_slice(&r[1..]);
        r[0]
    }
    match dims {
        1 => split(level1(c, base, strides, bases), gradient),
        2 => split(level2(c, base, strides, bases), gradient),
        3 => split(level3(c, base, strides, bases), gradient),
        _ => split(level4(c, base, strides, bases), gradient),
    }
}
