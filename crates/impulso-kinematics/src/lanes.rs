//! The tensor-product kernel on SIMD lanes: the four coefficients of axis 0 (adjacent in
//! memory) are one 4-lane vector, and the outer axes are contracted first, on whole vectors.
//!
//! The scalar kernel ([`crate::kernel`]) contracts axis 0 first, with two horizontal dot
//! products per row of four coefficients: `(D + 1)·4^D` scalar multiply–adds for the value
//! and the `D` derivatives. Here each row is loaded once as a vector and accumulated into
//! `D` vector accumulators (the value's and one per outer derivative), weighted by the outer
//! bases; axis 0 is contracted last, by `D + 1` dot products of four. About `D·4^(D−1)` vector
//! multiply–adds: a 4-D spline takes 192 instead of about 800 scalar ones.
//!
//! The vector operations are a [`Lanes`] implementation: pulp's AVX2 `f64x4` where the CPU has
//! it ([`pulp::x86::V3`]), plain `[f64; 4]` arrays elsewhere (baseline x86-64, aarch64: the
//! compiler vectorises them as it can, under `pulp::Arch::dispatch`). Both do the same
//! operations in the same order, multiplication and addition kept separate, so the numbers are
//! the same on every machine; they differ from the scalar kernel's by the order of the sums
//! only (rounding: within 1e-12 of the scale `max |c| Π Σ |B|`, tested in
//! `tests/kinematics/lanes.rs`). No `unsafe` here: pulp's token proves the features.

use crate::axis::Basis;
use crate::tensor::MAX_DIMS;

/// The four-lane operations the kernel needs. Every implementation computes exactly the same
/// numbers (lane-wise IEEE multiply, then add; dot products summed left to right).
pub(crate) trait Lanes: Copy {
    /// Four `f64`, one row of coefficients along axis 0 or an accumulator of such rows.
    type Row: Copy;
    fn zero(self) -> Self::Row;
    /// The four values at `at`.
    fn load(self, c: &[f64], at: usize) -> Self::Row;
    /// `acc + w x`, lane by lane.
    fn add_scaled(self, acc: Self::Row, w: f64, x: Self::Row) -> Self::Row;
    /// `x₀w₀ + x₁w₁ + x₂w₂ + x₃w₃`, left to right.
    fn dot(self, x: Self::Row, w: &[f64; 4]) -> f64;
}

/// Plain arrays: any CPU.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Portable;

impl Lanes for Portable {
    type Row = [f64; 4];

    #[inline(always)]
    fn zero(self) -> [f64; 4] {
        [0.0; 4]
    }

    #[inline(always)]
    fn load(self, c: &[f64], at: usize) -> [f64; 4] {
        let mut r = [0.0; 4];
        r.copy_from_slice(&c[at..at + 4]);
        r
    }

    #[inline(always)]
    fn add_scaled(self, mut acc: [f64; 4], w: f64, x: [f64; 4]) -> [f64; 4] {
        for (a, x) in acc.iter_mut().zip(x) {
            *a += w * x;
        }
        acc
    }

    #[inline(always)]
    fn dot(self, x: [f64; 4], w: &[f64; 4]) -> f64 {
        x[0] * w[0] + x[1] * w[1] + x[2] * w[2] + x[3] * w[3]
    }
}

#[cfg(target_arch = "x86_64")]
impl Lanes for pulp::x86::V3 {
    type Row = pulp::f64x4;

    #[inline(always)]
    fn zero(self) -> pulp::f64x4 {
        self.splat_f64x4(0.0)
    }

    #[inline(always)]
    fn load(self, c: &[f64], at: usize) -> pulp::f64x4 {
        pulp::cast(Portable.load(c, at))
    }

    #[inline(always)]
    fn add_scaled(self, acc: pulp::f64x4, w: f64, x: pulp::f64x4) -> pulp::f64x4 {
        self.add_f64x4(acc, self.mul_f64x4(self.splat_f64x4(w), x))
    }

    #[inline(always)]
    fn dot(self, x: pulp::f64x4, w: &[f64; 4]) -> f64 {
        Portable.dot(pulp::cast(x), w)
    }
}

/// One axis: the row at `base`.
#[inline(always)]
fn rows1<L: Lanes>(
    l: L,
    c: &[f64],
    base: usize,
    _strides: &[usize; MAX_DIMS],
    _b: &[&Basis; MAX_DIMS],
) -> [L::Row; 1] {
    [l.load(c, base)]
}

/// Defines the contraction of the outer axes `1..$d` from that of `1..$d − 1`: along axis
/// `$d − 1` the inner accumulators are weighted by `B`, and the inner value's by `B'` gives
/// the accumulator of that axis' derivative.
macro_rules! rows {
    ($name:ident, $inner:ident, $d:literal) => {
        #[inline(always)]
        fn $name<L: Lanes>(
            l: L,
            c: &[f64],
            base: usize,
            strides: &[usize; MAX_DIMS],
            b: &[&Basis; MAX_DIMS],
        ) -> [L::Row; $d] {
            let axis = b[$d - 1];
            let mut acc = [l.zero(); $d];
            for j in 0..4 {
                let inner = $inner(l, c, base + j * strides[$d - 1], strides, b);
                let w = axis.value[j];
                for i in 0..$d - 1 {
                    acc[i] = l.add_scaled(acc[i], w, inner[i]);
                }
                acc[$d - 1] = l.add_scaled(acc[$d - 1], axis.slope[j], inner[0]);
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
fn finish<L: Lanes, const N: usize>(
    l: L,
    acc: [L::Row; N],
    axis0: &Basis,
    gradient: &mut [f64],
) -> f64 {
    gradient[0] = l.dot(acc[0], &axis0.slope);
    for i in 1..N {
        gradient[i] = l.dot(acc[i], &axis0.value);
    }
    l.dot(acc[0], &axis0.value)
}

/// The value of a spline of `dims` (1 to 4) axes and its derivative along each axis, written
/// to `gradient[..dims]`: the same arguments and the same result (to rounding) as
/// [`crate::kernel::value_and_gradient`].
#[inline(always)]
pub(crate) fn value_and_gradient<L: Lanes>(
    l: L,
    dims: usize,
    c: &[f64],
    base: usize,
    strides: &[usize; MAX_DIMS],
    bases: &[&Basis; MAX_DIMS],
    gradient: &mut [f64],
) -> f64 {
    let axis0 = bases[0];
    match dims {
        1 => finish(l, rows1(l, c, base, strides, bases), axis0, gradient),
        2 => finish(l, rows2(l, c, base, strides, bases), axis0, gradient),
        3 => finish(l, rows3(l, c, base, strides, bases), axis0, gradient),
        _ => finish(l, rows4(l, c, base, strides, bases), axis0, gradient),
    }
}

/// Runs `op` with the best [`Lanes`] of this CPU, compiled for its instruction set: AVX2
/// (`f64x4`) where present, otherwise the portable arrays under pulp's dispatch.
#[inline(always)]
pub(crate) fn run<Op: WithLanes>(op: Op) -> Op::Output {
    #[cfg(target_arch = "x86_64")]
    if let Some(v3) = pulp::x86::V3::try_new() {
        return pulp::Simd::vectorize(v3, Vectorized { op, lanes: v3 });
    }
    pulp::Arch::new().dispatch(Vectorized {
        op,
        lanes: Portable,
    })
}

/// A computation over SIMD lanes ([`run`]).
pub(crate) trait WithLanes {
    type Output;
    fn with_lanes<L: Lanes>(self, lanes: L) -> Self::Output;
}

struct Vectorized<Op, L> {
    op: Op,
    lanes: L,
}

impl<Op: WithLanes, L: Lanes> pulp::WithSimd for Vectorized<Op, L> {
    type Output = Op::Output;

    #[inline(always)]
    fn with_simd<S: pulp::Simd>(self, _simd: S) -> Op::Output {
        self.op.with_lanes(self.lanes)
    }
}

/// One call of [`value_and_gradient`], its arguments by name ([`run`] it).
pub(crate) struct Kernel<'a> {
    pub(crate) dims: usize,
    pub(crate) coefficients: &'a [f64],
    pub(crate) base: usize,
    pub(crate) strides: &'a [usize; MAX_DIMS],
    pub(crate) bases: &'a [&'a Basis; MAX_DIMS],
    pub(crate) gradient: &'a mut [f64],
}

impl WithLanes for Kernel<'_> {
    type Output = f64;

    #[inline(always)]
    fn with_lanes<L: Lanes>(self, l: L) -> f64 {
        let k = self;
        value_and_gradient(
            l,
            k.dims,
            k.coefficients,
            k.base,
            k.strides,
            k.bases,
            k.gradient,
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::axis::Axis;

    /// Every [`Lanes`] gives the same bits, and the scalar kernel's numbers to rounding.
    #[test]
    fn every_lanes_gives_the_same_numbers() {
        let axes = [
            Axis::new(-1.0, 1.2, 5).unwrap(),
            Axis::new(0.0, 2.0, 3).unwrap(),
            Axis::new(-0.5, 0.5, 4).unwrap(),
            Axis::new(-2.0, 0.3, 6).unwrap(),
        ];
        let n: usize = axes.iter().map(Axis::n_coefficients).product();
        let c: Vec<f64> = (0..n)
            .map(|k| ((k * 7919) % 1000) as f64 / 500.0 - 1.0)
            .collect();
        let mut strides = [0; MAX_DIMS];
        let mut stride = 1;
        for (s, a) in strides.iter_mut().zip(&axes) {
            *s = stride;
            stride *= a.n_coefficients();
        }
        for (f, q) in [
            [0.3, 1.7, -0.2, -1.1],
            [-1.0, 0.0, 0.49, 0.3],
            [1.1, 0.9, 0.0, -2.0],
        ]
        .iter()
        .enumerate()
        {
            let b: Vec<Basis> = axes.iter().zip(q).map(|(a, &x)| a.basis(x)).collect();
            let refs = [&b[0], &b[1], &b[2], &b[3]];
            for dims in 1..=MAX_DIMS {
                let base: usize = (0..dims).map(|i| b[i].first * strides[i]).sum();
                let (mut g, mut r) = ([0.0; MAX_DIMS], [0.0; MAX_DIMS]);
                let v = value_and_gradient(Portable, dims, &c, base, &strides, &refs, &mut g);
                let s = crate::kernel::value_and_gradient(dims, &c, base, &strides, &refs, &mut r);
                assert!(
                    (v - s).abs() <= 1e-12 * 6f64.powi(dims as i32),
                    "{f} {dims}: {v} {s}"
                );
                for (x, y) in g.iter().zip(&r) {
                    assert!((x - y).abs() <= 1e-10 * 6f64.powi(dims as i32), "{x} {y}");
                }
                #[cfg(target_arch = "x86_64")]
                if let Some(v3) = pulp::x86::V3::try_new() {
                    let mut h = [0.0; MAX_DIMS];
                    let w = value_and_gradient(v3, dims, &c, base, &strides, &refs, &mut h);
                    assert_eq!(w.to_bits(), v.to_bits());
                    assert_eq!(h.map(f64::to_bits), g.map(f64::to_bits));
                }
            }
        }
    }
}
