//! The tensor-product kernel on SIMD lanes: the four coefficients of axis 0 (adjacent in
//! memory) are one 4-lane vector, and the outer axes are contracted first, on whole vectors.
//!
//! The scalar kernel ([`crate::kernel`]) contracts axis 0 first, with two horizontal dot
//! products per row of four coefficients: `(D + 1)·4^D` scalar multiply–adds for the value
//! and the `D` derivatives. Here each row is loaded once as a vector and accumulated into
//! `D` vector accumulators (the value's and one per outer derivative), weighted by the outer
//! bases; axis 0 is contracted last, by `D + 1` dot products of four, done four at a time as a
//! transposed sum. About `D·4^(D−1)` vector multiply–adds: a 4-D spline takes 192 instead of
//! about 800 scalar ones.
//!
//! The vector operations are a [`Lanes`] implementation: pulp's AVX2 `f64x4` with FMA where the
//! CPU has it ([`pulp::x86::V3`]), plain `[f64; 4]` arrays elsewhere (baseline x86-64, aarch64:
//! the compiler vectorises them as it can, under `pulp::Arch::dispatch`). Both do the same
//! operations in the same order; the AVX2 lanes fuse each multiply–add (one rounding instead of
//! two), so the two differ in the last bits, and both differ from the scalar kernel by the
//! order of the sums (within 1e-12 of the scale `max |c| Π Σ |B|`, tested here and in
//! `tests/kinematics/lanes.rs`). No `unsafe` here: pulp's token proves the features.
//!
//! [`four_mtus`] is the other layout: four MTUs whose splines share their axes, one per lane,
//! their coefficients interleaved; the scalar kernel's contraction on vectors of four MTUs.
//!
//! Row offsets are computed from `u32` strides (a set holds fewer than 2³² coefficients), so
//! the compiler knows they cannot overflow and each row costs one bounds check.

use crate::axis::Basis;
use crate::tensor::MAX_DIMS;

/// The four-lane operations the kernel needs. Every implementation computes the same numbers
/// up to the rounding of its multiply–adds (fused or not); the sums are in the same order.
pub(crate) trait Lanes: Copy {
    /// Four `f64`, one row of coefficients along axis 0 or an accumulator of such rows.
    type Row: Copy;
    fn zero(self) -> Self::Row;
    /// `[w; 4]`.
    fn splat(self, w: f64) -> Self::Row;
    /// The four values at `c[at..at + 4]`.
    fn load(self, c: &[f64], at: usize) -> Self::Row;
    /// `acc + w x`, lane by lane (fused where the lanes have FMA).
    fn mul_add(self, w: Self::Row, x: Self::Row, acc: Self::Row) -> Self::Row;
    /// The four dot products `x_k · w_k`, each summed as `(p₀ + p₁) + (p₂ + p₃)` of the
    /// products `p_j = x_kj w_kj`.
    fn dots(self, x: [Self::Row; 4], w: [Self::Row; 4]) -> [f64; 4];
    /// One dot product, summed as in [`Lanes::dots`].
    fn dot(self, x: Self::Row, w: Self::Row) -> f64;
    /// The four lanes.
    fn to_array(self, x: Self::Row) -> [f64; 4];
}

/// Plain arrays: any CPU; multiplications and additions rounded separately.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Portable;

impl Lanes for Portable {
    type Row = [f64; 4];

    #[inline(always)]
    fn zero(self) -> [f64; 4] {
        [0.0; 4]
    }

    #[inline(always)]
    fn splat(self, w: f64) -> [f64; 4] {
        [w; 4]
    }

    #[inline(always)]
    fn load(self, c: &[f64], at: usize) -> [f64; 4] {
        let mut r = [0.0; 4];
        r.copy_from_slice(&c[at..at + 4]);
        r
    }

    #[inline(always)]
    fn mul_add(self, w: [f64; 4], x: [f64; 4], mut acc: [f64; 4]) -> [f64; 4] {
        for ((a, w), x) in acc.iter_mut().zip(w).zip(x) {
            *a += w * x;
        }
        acc
    }

    #[inline(always)]
    fn dots(self, x: [[f64; 4]; 4], w: [[f64; 4]; 4]) -> [f64; 4] {
        [
            self.dot(x[0], w[0]),
            self.dot(x[1], w[1]),
            self.dot(x[2], w[2]),
            self.dot(x[3], w[3]),
        ]
    }

    #[inline(always)]
    fn dot(self, x: [f64; 4], w: [f64; 4]) -> f64 {
        (x[0] * w[0] + x[1] * w[1]) + (x[2] * w[2] + x[3] * w[3])
    }

    #[inline(always)]
    fn to_array(self, x: [f64; 4]) -> [f64; 4] {
        x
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
    fn splat(self, w: f64) -> pulp::f64x4 {
        self.splat_f64x4(w)
    }

    #[inline(always)]
    fn load(self, c: &[f64], at: usize) -> pulp::f64x4 {
        pulp::cast(Portable.load(c, at))
    }

    #[inline(always)]
    fn mul_add(self, w: pulp::f64x4, x: pulp::f64x4, acc: pulp::f64x4) -> pulp::f64x4 {
        self.mul_add_f64x4(w, x, acc)
    }

    #[inline(always)]
    fn dots(self, x: [pulp::f64x4; 4], w: [pulp::f64x4; 4]) -> [f64; 4] {
        let p = |k: usize| pulp::cast(self.mul_f64x4(x[k], w[k]));
        // [p0₀ + p0₁, p1₀ + p1₁, p0₂ + p0₃, p1₂ + p1₃] and the same of p2, p3; then the low
        // halves of both plus the high halves: (pk₀ + pk₁) + (pk₂ + pk₃) in lane k.
        let h01 = self.avx._mm256_hadd_pd(p(0), p(1));
        let h23 = self.avx._mm256_hadd_pd(p(2), p(3));
        let lo = self.avx._mm256_permute2f128_pd::<0x20>(h01, h23);
        let hi = self.avx._mm256_permute2f128_pd::<0x31>(h01, h23);
        pulp::cast(self.add_f64x4(pulp::cast(lo), pulp::cast(hi)))
    }

    #[inline(always)]
    fn dot(self, x: pulp::f64x4, w: pulp::f64x4) -> f64 {
        Portable.dot(pulp::cast(x), pulp::cast(w))
    }

    #[inline(always)]
    fn to_array(self, x: pulp::f64x4) -> [f64; 4] {
        pulp::cast(x)
    }
}

/// One axis: the row at `at`.
#[inline(always)]
fn rows1<L: Lanes>(
    l: L,
    c: &[f64],
    at: usize,
    _strides: &[usize; MAX_DIMS],
    _b: &[&Basis; MAX_DIMS],
) -> [L::Row; 1] {
    [l.load(c, at)]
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
            at: usize,
            strides: &[usize; MAX_DIMS],
            b: &[&Basis; MAX_DIMS],
        ) -> [L::Row; $d] {
            let axis = b[$d - 1];
            let mut acc = [l.zero(); $d];
            for j in 0..4 {
                let inner = $inner(l, c, at + j * strides[$d - 1], strides, b);
                let w = l.splat(axis.value[j]);
                for i in 0..$d - 1 {
                    acc[i] = l.mul_add(w, inner[i], acc[i]);
                }
                acc[$d - 1] = l.mul_add(l.splat(axis.slope[j]), inner[0], acc[$d - 1]);
            }
            acc
        }
    };
}

rows!(rows2, rows1, 2);
rows!(rows3, rows2, 3);
rows!(rows4, rows3, 4);

/// Axis 0 contracted last: the value and the derivative along axis 0 from the value's
/// accumulator, the derivative along axis `i ≥ 1` from its own; four dot products at once.
/// The derivatives go to `gradient[..N]`, negated if `negate` (the weights are negated, which
/// is exact: the same numbers with the other sign).
#[inline(always)]
fn finish<L: Lanes, const N: usize>(
    l: L,
    acc: [L::Row; N],
    axis0: &Basis,
    gradient: &mut [f64],
    negate: bool,
) -> f64 {
    let v = l.load(&axis0.value, 0);
    let sign = |x: &[f64; 4]| {
        if negate {
            l.load(&x.map(|x| -x), 0)
        } else {
            l.load(x, 0)
        }
    };
    let (gv, gs) = (sign(&axis0.value), sign(&axis0.slope));
    let pick = |i: usize| if i < N { acc[i] } else { l.zero() };
    let d = l.dots([acc[0], acc[0], pick(1), pick(2)], [v, gs, gv, gv]);
    let gradient = &mut gradient[..N];
    gradient[..N.min(3)].copy_from_slice(&d[1..1 + N.min(3)]);
    if N == 4 {
        gradient[N - 1] = l.dot(acc[N - 1], gv);
    }
    d[0]
}

/// The value of a spline of `dims` (1 to 4) axes and its derivative along each axis, written
/// to `gradient[..dims]` (negated if `negate`: the moment arms): the same arguments and the same
/// result (to rounding) as [`crate::kernel::value_and_gradient`], except that `c` starts at the
/// first coefficient of the cell (`&coefficients[base..]`) and the strides are `u32`.
#[inline(always)]
pub(crate) fn value_and_gradient<L: Lanes>(
    l: L,
    dims: usize,
    c: &[f64],
    strides: &[u32; MAX_DIMS],
    bases: &[&Basis; MAX_DIMS],
    gradient: &mut [f64],
    negate: bool,
) -> f64 {
    let s = strides.map(|s| s as usize);
    // The cell's coefficients end within `3 Σ s_i + 4` (`i` from 1 to `dims − 1`): one bounds
    // check here, from which the compiler can prove most rows'.
    let (axis0, g) = (bases[0], gradient);
    match dims {
        1 => finish(l, rows1(l, &c[..4], 0, &s, bases), axis0, g, negate),
        2 => {
            let c = &c[..3 * s[1] + 4];
            finish(l, rows2(l, c, 0, &s, bases), axis0, g, negate)
        }
        3 => {
            let c = &c[..3 * (s[1] + s[2]) + 4];
            finish(l, rows3(l, c, 0, &s, bases), axis0, g, negate)
        }
        _ => {
            let c = &c[..3 * (s[1] + s[2] + s[3]) + 4];
            finish(l, rows4(l, c, 0, &s, bases), axis0, g, negate)
        }
    }
}

/// Four MTUs whose splines share all their axes, one per lane: their coefficients interleaved
/// (`c[4 k + lane]` is coefficient `k` of the lane's MTU), so a row of four axis-0 coefficients
/// is four vectors and the contraction is the scalar kernel's ([`crate::kernel`]), axis 0 first,
/// on vectors of four MTUs: no horizontal sums, and the bookkeeping of one MTU for four.
/// `[value, ∂/∂q₀, …, ∂/∂q_{D−1}]`, each for the four MTUs.
#[inline(always)]
fn mtus1<L: Lanes>(
    l: L,
    c: &[f64],
    at: usize,
    _strides: &[usize; MAX_DIMS],
    b: &[&Basis; MAX_DIMS],
) -> [L::Row; 2] {
    let axis = b[0];
    let mut acc = [l.zero(); 2];
    for j in 0..4 {
        let x = l.load(c, at + 4 * j);
        acc[0] = l.mul_add(l.splat(axis.value[j]), x, acc[0]);
        acc[1] = l.mul_add(l.splat(axis.slope[j]), x, acc[1]);
    }
    acc
}

/// The contraction of axes `0..$d` from that of `0..$d − 1` for four MTUs in lanes (as
/// [`crate::kernel`]'s `level!`).
macro_rules! mtus {
    ($name:ident, $inner:ident, $d:literal) => {
        #[inline(always)]
        fn $name<L: Lanes>(
            l: L,
            c: &[f64],
            at: usize,
            strides: &[usize; MAX_DIMS],
            b: &[&Basis; MAX_DIMS],
        ) -> [L::Row; $d + 1] {
            let axis = b[$d - 1];
            let mut acc = [l.zero(); $d + 1];
            for j in 0..4 {
                let inner = $inner(l, c, at + j * strides[$d - 1], strides, b);
                let w = l.splat(axis.value[j]);
                for i in 0..$d {
                    acc[i] = l.mul_add(w, inner[i], acc[i]);
                }
                acc[$d] = l.mul_add(l.splat(axis.slope[j]), inner[0], acc[$d]);
            }
            acc
        }
    };
}

mtus!(mtus2, mtus1, 2);
mtus!(mtus3, mtus2, 3);
mtus!(mtus4, mtus3, 4);

/// Four MTUs of `dims` axes in lanes: their lengths and, per axis, their derivatives
/// (`out[0]` and `out[1 + i]`, lane `m` for the group's MTU `m`). `c` starts at the cell's
/// first interleaved coefficient; `strides` count coefficients (not interleaved numbers).
#[inline(always)]
pub(crate) fn four_mtus<L: Lanes>(
    l: L,
    dims: usize,
    c: &[f64],
    strides: &[u32; MAX_DIMS],
    bases: &[&Basis; MAX_DIMS],
) -> [[f64; 4]; MAX_DIMS + 1] {
    let s = strides.map(|s| 4 * s as usize);
    let mut out = [[0.0; 4]; MAX_DIMS + 1];
    fn put<L: Lanes, const N: usize>(l: L, r: [L::Row; N], out: &mut [[f64; 4]; MAX_DIMS + 1]) {
        for (o, r) in out.iter_mut().zip(r) {
            *o = l.to_array(r);
        }
    }
    match dims {
        1 => put(l, mtus1(l, &c[..16], 0, &s, bases), &mut out),
        2 => put(l, mtus2(l, &c[..3 * s[1] + 16], 0, &s, bases), &mut out),
        3 => put(
            l,
            mtus3(l, &c[..3 * (s[1] + s[2]) + 16], 0, &s, bases),
            &mut out,
        ),
        _ => {
            let c = &c[..3 * (s[1] + s[2] + s[3]) + 16];
            put(l, mtus4(l, c, 0, &s, bases), &mut out)
        }
    }
    out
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
    /// From the cell's first coefficient on.
    pub(crate) coefficients: &'a [f64],
    pub(crate) strides: &'a [u32; MAX_DIMS],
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
            k.strides,
            k.bases,
            k.gradient,
            false,
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::axis::Axis;

    /// Every [`Lanes`] gives the scalar kernel's numbers to rounding, and so each other's: the
    /// AVX2 lanes fuse their multiply–adds, so they agree with the portable ones within 1e-12
    /// of the terms' scale `max |c| Π Σ |B|`, not bit for bit.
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
        let strides = crate::tensor::strides(&axes);
        let lane_strides = crate::tensor::lane_strides(strides);
        let sum = |w: &[f64; 4]| w.iter().map(|x| x.abs()).sum::<f64>();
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
                // |c| ≤ 1: the scale of the value and of each derivative.
                let scale: f64 = b[..dims].iter().map(|x| sum(&x.value)).product();
                let slope_scale = |i: usize| scale / sum(&b[i].value) * sum(&b[i].slope);
                let close = |x: f64, y: f64, scale: f64| (x - y).abs() <= 1e-12 * scale;
                let base: usize = (0..dims).map(|i| b[i].first * strides[i]).sum();
                let (mut g, mut r) = ([0.0; MAX_DIMS], [0.0; MAX_DIMS]);
                let window = &c[base..];
                let v =
                    value_and_gradient(Portable, dims, window, &lane_strides, &refs, &mut g, false);
                let s = crate::kernel::value_and_gradient(dims, &c, base, &strides, &refs, &mut r);
                assert!(close(v, s, scale), "{f} {dims}: {v} {s}");
                // Negated moment arms: the same numbers, exactly.
                let mut n = [0.0; MAX_DIMS];
                let u =
                    value_and_gradient(Portable, dims, window, &lane_strides, &refs, &mut n, true);
                assert_eq!(u.to_bits(), v.to_bits());
                assert!((0..dims).all(|i| (-n[i]).to_bits() == g[i].to_bits()));
                for i in 0..dims {
                    assert!(close(g[i], r[i], slope_scale(i)), "{f} {dims}: {g:?} {r:?}");
                }
                #[cfg(target_arch = "x86_64")]
                if let Some(v3) = pulp::x86::V3::try_new() {
                    let mut h = [0.0; MAX_DIMS];
                    let w =
                        value_and_gradient(v3, dims, window, &lane_strides, &refs, &mut h, false);
                    assert!(close(w, v, scale), "{f} {dims}: {w} {v}");
                    for i in 0..dims {
                        assert!(close(h[i], g[i], slope_scale(i)), "{f} {dims}: {h:?} {g:?}");
                    }
                    let mut n = [0.0; MAX_DIMS];
                    let u =
                        value_and_gradient(v3, dims, window, &lane_strides, &refs, &mut n, true);
                    assert_eq!(u.to_bits(), w.to_bits());
                    assert!((0..dims).all(|i| (-n[i]).to_bits() == h[i].to_bits()));
                }
            }
        }
    }
}
