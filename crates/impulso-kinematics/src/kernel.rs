//! The evaluation kernel: value and gradient of a tensor-product spline from per-axis bases.
//!
//! With four non-zero basis functions per axis, a `D`-dimensional spline is a sum of `4^D`
//! terms `c_k Π_i B_{k_i}(q_i)`. The kernel contracts the first two axes together, then one
//! axis at a time outwards, carrying the value and the partial derivatives of the axes already
//! contracted: about `(D + 1)·4^D` multiply–adds for the value and all `D` derivatives.
//!
//! For the first two axes the 16 weights `B_{j0}B_{j1}`, `B'_{j0}B_{j1}` and `B_{j0}B'_{j1}`
//! are formed once per spline and frame; each 4 × 4 block of coefficients (four contiguous rows
//! of axis 0) is then reduced with element-wise accumulators, which the compiler turns into
//! SIMD operations, with one horizontal sum per block.

use crate::axis::Basis;

/// What the contraction of one spline at one frame needs.
struct Context<'a> {
    c: &'a [f64],
    strides: &'a [usize; 4],
    bases: &'a [&'a Basis; 4],
    /// `[B_{j0}B_{j1}, B'_{j0}B_{j1}, B_{j0}B'_{j1}]`, index `4·j1 + j0`.
    pair: [[f64; 16]; 3],
}

impl<'a> Context<'a> {
    fn new(c: &'a [f64], strides: &'a [usize; 4], bases: &'a [&'a Basis; 4]) -> Self {
        let (b0, b1) = (bases[0], bases[1]);
        let mut pair = [[0.0; 16]; 3];
        for j1 in 0..4 {
            for j0 in 0..4 {
                pair[0][4 * j1 + j0] = b0.value[j0] * b1.value[j1];
                pair[1][4 * j1 + j0] = b0.slope[j0] * b1.value[j1];
                pair[2][4 * j1 + j0] = b0.value[j0] * b1.slope[j1];
            }
        }
        Context {
            c,
            strides,
            bases,
            pair,
        }
    }
}

/// Contracts axis 0 alone: `[Σ c_j B_j, Σ c_j B'_j]` over the four coefficients at `base`.
#[inline(always)]
fn level1(c: &[f64], base: usize, b: &Basis) -> [f64; 2] {
    let row = &c[base..base + 4];
    let (w, d) = (&b.value, &b.slope);
    [
        row[0] * w[0] + row[1] * w[1] + row[2] * w[2] + row[3] * w[3],
        row[0] * d[0] + row[1] * d[1] + row[2] * d[2] + row[3] * d[3],
    ]
}

/// Contracts axes 0 and 1 over the 4 × 4 block at `base`: value and the two derivatives.
#[inline(always)]
fn level2(x: &Context<'_>, base: usize) -> [f64; 3] {
    let mut acc = [[0.0; 4]; 3];
    for j1 in 0..4 {
        let start = base + j1 * x.strides[1];
        let row = &x.c[start..start + 4];
        for (a, w) in acc.iter_mut().zip(&x.pair) {
            let w = &w[4 * j1..4 * j1 + 4];
            for k in 0..4 {
                a[k] += row[k] * w[k];
            }
        }
    }
    acc.map(|a| (a[0] + a[1]) + (a[2] + a[3]))
}

/// Defines the contraction of `$d` axes from that of `$d − 1`: along axis `$d − 1` the inner
/// value and derivatives are weighted by `B`, and the inner value by `B'` gives the new
/// derivative.
macro_rules! level {
    ($name:ident, $inner:ident, $d:literal) => {
        #[inline(always)]
        fn $name(x: &Context<'_>, base: usize) -> [f64; $d + 1] {
            let axis = x.bases[$d - 1];
            let mut acc = [0.0; $d + 1];
            for j in 0..4 {
                let inner = $inner(x, base + j * x.strides[$d - 1]);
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
    if dims == 1 {
        return split(level1(c, base, bases[0]), gradient);
    }
    let x = Context::new(c, strides, bases);
    match dims {
        2 => split(level2(&x, base), gradient),
        3 => split(level3(&x, base), gradient),
        _ => split(level4(&x, base), gradient),
    }
}
