//! The tensor-product kernel on SIMD lanes: the four coefficients of axis 0 (adjacent in
//! memory) are one 4-lane vector, and the outer axes are contracted first, on whole vectors.
//!
//! The scalar kernel ([`crate::kernel`]) contracts axis 0 first, with two horizontal dot
//! products per row of four coefficients: `(D + 1)·4^D` scalar multiply–adds for the value
//! and the `D` derivatives. Here each row is loaded once as a vector and accumulated into
//! `D` vector accumulators (the value's and one per outer derivative), weighted by the outer
//! bases; axis 0 is contracted last, by `D + 1` dot products of four. About `D·4^(D−1)` vector
//! multiply–adds: a 4-D spline takes 192 instead of 1280 scalar ones.
//!
//! Multiplication and addition stay separate operations (Rust does not contract them), so
//! the numbers are the same on every machine; they differ from the scalar kernel's by the
//! order of the sums only (rounding: within 1e-12 of the scale `Σ |c_k| Π |B|`, tested in
//! `tests/kinematics/lanes.rs`). Callers run it inside `pulp::Arch::dispatch`, which compiles
//! the loops for AVX2 where the CPU has it (and for baseline x86-64 or aarch64 elsewhere).

use crate::axis::Basis;
use crate::tensor::MAX_DIMS;

/// One row of four coefficients along axis 0, or an accumulator of such rows.
type Row = [f64; 4];

#[inline(always)]
fn row(c: &[f64], at: usize) -> Row {
    let mut r = [0.0; 4];
    r.copy_from_slice(&c[at..at + 4]);
    r
}

/// `acc += w x`, lane by lane.
#[inline(always)]
fn add_scaled(acc: &mut Row, w: f64, x: &Row) {
    for (a, x) in acc.iter_mut().zip(x) {
        *a += w * x;
    }
}

#[inline(always)]
fn dot(x: &Row, w: &[f64; 4]) -> f64 {
    x[0] * w[0] + x[1] * w[1] + x[2] * w[2] + x[3] * w[3]
}

/// One axis: the row at `base`.
#[inline(always)]
fn rows1(
    c: &[f64],
    base: usize,
    _strides: &[usize; MAX_DIMS],
    _b: &[&Basis; MAX_DIMS],
) -> [Row; 1] {
    [row(c, base)]
}

/// Defines the contraction of the outer axes `1..$d` from that of `1..$d − 1`: along axis
/// `$d − 1` the inner accumulators are weighted by `B`, and the inner value's by `B'` gives
/// the accumulator of that axis' derivative.
macro_rules! rows {
    ($name:ident, $inner:ident, $d:literal) => {
        #[inline(always)]
        fn $name(
            c: &[f64],
            base: usize,
            strides: &[usize; MAX_DIMS],
            b: &[&Basis; MAX_DIMS],
        ) -> [Row; $d] {
            let axis = b[$d - 1];
            let mut acc = [[0.0; 4]; $d];
            for j in 0..4 {
                let inner = $inner(c, base + j * strides[$d - 1], strides, b);
                let w = axis.value[j];
                for i in 0..$d - 1 {
                    add_scaled(&mut acc[i], w, &inner[i]);
                }
                add_scaled(&mut acc[$d - 1], axis.slope[j], &inner[0]);
            }
            acc
        }
    };
}

rows!(rows2, rows1, 2);
rows!(rows3, rows2, 3);
rows!(rows4, rows3, 4);

/// Axis 0 contracted last: the value and the derivative along axis 0 from the value's
/// accumulator, the derivative along axis `i ≥ 1` from its own.
#[inline(always)]
fn finish<const N: usize>(acc: [Row; N], axis0: &Basis, gradient: &mut [f64]) -> f64 {
    gradient[0] = dot(&acc[0], &axis0.slope);
    for i in 1..N {
        gradient[i] = dot(&acc[i], &axis0.value);
    }
    dot(&acc[0], &axis0.value)
}

/// The value of a spline of `dims` (1 to 4) axes and its derivative along each axis, written
/// to `gradient[..dims]`: the same arguments and the same result (to rounding) as
/// [`crate::kernel::value_and_gradient`].
#[inline(always)]
pub(crate) fn value_and_gradient(
    dims: usize,
    c: &[f64],
    base: usize,
    strides: &[usize; MAX_DIMS],
    bases: &[&Basis; MAX_DIMS],
    gradient: &mut [f64],
) -> f64 {
    let axis0 = bases[0];
    match dims {
        1 => finish(rows1(c, base, strides, bases), axis0, gradient),
        2 => finish(rows2(c, base, strides, bases), axis0, gradient),
        3 => finish(rows3(c, base, strides, bases), axis0, gradient),
        _ => finish(rows4(c, base, strides, bases), axis0, gradient),
    }
}

/// One call of [`value_and_gradient`] (the arguments by name) compiled by pulp for the
/// machine's best instruction set.
pub(crate) struct Kernel<'a> {
    pub(crate) dims: usize,
    pub(crate) coefficients: &'a [f64],
    pub(crate) base: usize,
    pub(crate) strides: &'a [usize; MAX_DIMS],
    pub(crate) bases: &'a [&'a Basis; MAX_DIMS],
    pub(crate) gradient: &'a mut [f64],
}

impl pulp::WithSimd for Kernel<'_> {
    type Output = f64;

    #[inline(always)]
    fn with_simd<S: pulp::Simd>(self, _simd: S) -> f64 {
        let k = self;
        value_and_gradient(
            k.dims,
            k.coefficients,
            k.base,
            k.strides,
            k.bases,
            k.gradient,
        )
    }
}
