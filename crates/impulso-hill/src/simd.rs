//! Four-lane vector arithmetic for the MTUs in lanes ([`crate::step_lanes`]): a [`Lanes`]
//! implementation on pulp's AVX2 `f64x4` where the CPU has it, plain `[f64; 4]` arrays
//! elsewhere (baseline x86-64, aarch64), chosen at run time by [`run`], and [`exp`], the
//! exponential of four numbers at once (Cody–Waite range reduction and a degree-13
//! polynomial, within 1e-15 relative of the C library's `exp`; `tests`). Both
//! implementations do the same IEEE operations in the same order (no fused multiply–add), so
//! their numbers are identical.

/// Four `f64` lanes, with the few operations [`exp`] needs.
pub(crate) trait Lanes: Copy {
    /// Four `f64`.
    type V: Copy;
    /// From an array.
    fn load(self, x: [f64; 4]) -> Self::V;
    /// To an array.
    fn store(self, v: Self::V) -> [f64; 4];
    /// `x` in every lane.
    fn splat(self, x: f64) -> Self::V;
    /// `a + b`.
    fn add(self, a: Self::V, b: Self::V) -> Self::V;
    /// `a − b`.
    fn sub(self, a: Self::V, b: Self::V) -> Self::V;
    /// `a · b`.
    fn mul(self, a: Self::V, b: Self::V) -> Self::V;
    /// `x` clamped to `[lo, hi]` (a NaN comes out as one of the bounds: see [`exp`]).
    fn clamp(self, x: Self::V, lo: f64, hi: f64) -> Self::V;
    /// `2^k` for `k = t − SHIFTER` an integer in `[−1022, 1023]`, `t` holding it in its low
    /// mantissa bits (see [`exp`]).
    fn pow2(self, t: Self::V) -> Self::V;
    /// `x` where `x` is NaN, else `r`.
    fn keep_nan(self, x: Self::V, r: Self::V) -> Self::V;
}

/// `1.5·2^52`: adding it rounds a number below `2^51` in magnitude to an integer, held in the
/// low bits of the sum's mantissa.
const SHIFTER: f64 = 6_755_399_441_055_744.0;

/// `2^k` from the bits of `t = k + SHIFTER`: the low 12 bits of `t`'s bits are `k` modulo
/// 4096, so `(bits + 1023) << 52` is the biased exponent of `2^k`.
#[inline(always)]
fn pow2_bits(t: u64) -> u64 {
    t.wrapping_add(1023) << 52
}

/// Plain arrays (any CPU).
#[derive(Debug, Clone, Copy)]
pub(crate) struct Portable;

impl Lanes for Portable {
    type V = [f64; 4];

    #[inline(always)]
    fn load(self, x: [f64; 4]) -> [f64; 4] {
        x
    }
    #[inline(always)]
    fn store(self, v: [f64; 4]) -> [f64; 4] {
        v
    }
    #[inline(always)]
    fn splat(self, x: f64) -> [f64; 4] {
        [x; 4]
    }
    #[inline(always)]
    fn add(self, a: [f64; 4], b: [f64; 4]) -> [f64; 4] {
        std::array::from_fn(|j| a[j] + b[j])
    }
    #[inline(always)]
    fn sub(self, a: [f64; 4], b: [f64; 4]) -> [f64; 4] {
        std::array::from_fn(|j| a[j] - b[j])
    }
    #[inline(always)]
    fn mul(self, a: [f64; 4], b: [f64; 4]) -> [f64; 4] {
        std::array::from_fn(|j| a[j] * b[j])
    }
    #[inline(always)]
    fn clamp(self, x: [f64; 4], lo: f64, hi: f64) -> [f64; 4] {
        // As `max` then `min` of AVX (`vmaxpd`, `vminpd`): a NaN gives the bound.
        std::array::from_fn(|j| {
            let v = if x[j] > lo { x[j] } else { lo };
            if v < hi { v } else { hi }
        })
    }
    #[inline(always)]
    fn pow2(self, t: [f64; 4]) -> [f64; 4] {
        std::array::from_fn(|j| f64::from_bits(pow2_bits(t[j].to_bits())))
    }
    #[inline(always)]
    fn keep_nan(self, x: [f64; 4], r: [f64; 4]) -> [f64; 4] {
        std::array::from_fn(|j| if x[j].is_nan() { x[j] } else { r[j] })
    }
}

#[cfg(target_arch = "x86_64")]
impl Lanes for pulp::x86::V3 {
    type V = pulp::f64x4;

    #[inline(always)]
    fn load(self, x: [f64; 4]) -> pulp::f64x4 {
        pulp::bytemuck::cast(x)
    }
    #[inline(always)]
    fn store(self, v: pulp::f64x4) -> [f64; 4] {
        pulp::bytemuck::cast(v)
    }
    #[inline(always)]
    fn splat(self, x: f64) -> pulp::f64x4 {
        self.splat_f64x4(x)
    }
    #[inline(always)]
    fn add(self, a: pulp::f64x4, b: pulp::f64x4) -> pulp::f64x4 {
        self.add_f64x4(a, b)
    }
    #[inline(always)]
    fn sub(self, a: pulp::f64x4, b: pulp::f64x4) -> pulp::f64x4 {
        self.sub_f64x4(a, b)
    }
    #[inline(always)]
    fn mul(self, a: pulp::f64x4, b: pulp::f64x4) -> pulp::f64x4 {
        self.mul_f64x4(a, b)
    }
    #[inline(always)]
    fn clamp(self, x: pulp::f64x4, lo: f64, hi: f64) -> pulp::f64x4 {
        // Selections rather than `vmaxpd`/`vminpd`, to give a NaN the portable lanes' bound.
        let lo_v = self.splat_f64x4(lo);
        let hi_v = self.splat_f64x4(hi);
        let v = self.select_f64x4(self.cmp_gt_f64x4(x, lo_v), x, lo_v);
        self.select_f64x4(self.cmp_lt_f64x4(v, hi_v), v, hi_v)
    }
    #[inline(always)]
    fn pow2(self, t: pulp::f64x4) -> pulp::f64x4 {
        let bits: pulp::u64x4 = pulp::bytemuck::cast(t);
        let biased = self.wrapping_add_u64x4(bits, self.splat_u64x4(1023));
        pulp::bytemuck::cast(self.shl_const_u64x4::<52>(biased))
    }
    #[inline(always)]
    fn keep_nan(self, x: pulp::f64x4, r: pulp::f64x4) -> pulp::f64x4 {
        self.select_f64x4(self.cmp_eq_f64x4(x, x), r, x)
    }
}

/// `e^x` in each lane, within 1e-15 relative of the C library's `exp` over the whole range
/// (subnormal results to within their spacing); `+∞` above 709.78, 0 below −745.1, NaN for
/// NaN. The reduction `x = k ln 2 + r`, `|r| ≤ ln 2 / 2`, with `ln 2` split in two (Cody and
/// Waite: `k ln2_hi` is exact), the Taylor polynomial of degree 13 in `r` (truncation below
/// 5e-18) by Estrin's scheme, and `2^k` as two factors (`2^(k − k₁) 2^k₁`, `k₁` clamped to ±1000) so that
/// overflow and gradual underflow round once, in the last product.
#[inline(always)]
pub(crate) fn exp<L: Lanes>(l: L, x: L::V) -> L::V {
    const LOG2_E: f64 = std::f64::consts::LOG2_E;
    // fdlibm's split of ln 2: the high part has 21 trailing zero bits.
    const LN2_HI: f64 = f64::from_bits(0x3fe6_2e42_fee0_0000);
    const LN2_LO: f64 = f64::from_bits(0x3dea_39ef_3579_3c76);
    // 1/n!, n = 0..=13.
    const C: [f64; 14] = [
        1.0,
        1.0,
        1.0 / 2.0,
        1.0 / 6.0,
        1.0 / 24.0,
        1.0 / 120.0,
        1.0 / 720.0,
        1.0 / 5_040.0,
        1.0 / 40_320.0,
        1.0 / 362_880.0,
        1.0 / 3_628_800.0,
        1.0 / 39_916_800.0,
        1.0 / 479_001_600.0,
        1.0 / 6_227_020_800.0,
    ];
    let shifter = l.splat(SHIFTER);
    // |x| ≤ 1400: k within ±2020, each factor's exponent within ±1020.
    let xc = l.clamp(x, -1400.0, 1400.0);
    let t = l.add(l.mul(xc, l.splat(LOG2_E)), shifter);
    let k = l.sub(t, shifter);
    let r = l.sub(
        l.sub(xc, l.mul(k, l.splat(LN2_HI))),
        l.mul(k, l.splat(LN2_LO)),
    );
    // Estrin's scheme: a dependency chain of four multiply–adds instead of Horner's 13 (the
    // exponential is on each Newton round's critical path).
    // (No closures: they would not inherit the caller's instruction set.)
    let r2 = l.mul(r, r);
    let r4 = l.mul(r2, r2);
    let r8 = l.mul(r4, r4);
    let pairs: [L::V; 7] = std::array::from_fn(|i| horner(l, C[2 * i], C[2 * i + 1], r));
    let low = horner_v(
        l,
        horner_v(l, pairs[0], pairs[1], r2),
        horner_v(l, pairs[2], pairs[3], r2),
        r4,
    );
    let high = horner_v(l, horner_v(l, pairs[4], pairs[5], r2), pairs[6], r4);
    let p = horner_v(l, low, high, r8);
    let k1 = l.clamp(k, -1000.0, 1000.0);
    let k2 = l.sub(k, k1);
    let scaled = l.mul(
        l.mul(p, l.pow2(l.add(k2, shifter))),
        l.pow2(l.add(k1, shifter)),
    );
    l.keep_nan(x, scaled)
}

/// `a + b x` for constants `a`, `b`.
#[inline(always)]
fn horner<L: Lanes>(l: L, a: f64, b: f64, x: L::V) -> L::V {
    l.add(l.splat(a), l.mul(l.splat(b), x))
}

/// `a + b x`.
#[inline(always)]
fn horner_v<L: Lanes>(l: L, a: L::V, b: L::V, x: L::V) -> L::V {
    l.add(a, l.mul(b, x))
}

/// A computation over four lanes, for [`run`].
pub(crate) trait WithLanes {
    /// What it returns.
    type Output;
    /// Runs it on `lanes`.
    fn with_lanes<L: Lanes>(self, lanes: L) -> Self::Output;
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

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn exp4<L: Lanes>(l: L, x: [f64; 4]) -> [f64; 4] {
        l.store(exp(l, l.load(x)))
    }

    /// Within `tol` relative of libm's, or within one subnormal spacing below the normal range.
    fn close(ours: f64, libm: f64, tol: f64) -> bool {
        if libm.is_nan() {
            return ours.is_nan();
        }
        if libm.is_infinite() || libm == 0.0 {
            return ours == libm || (ours - libm).abs() <= f64::MIN_POSITIVE * 1e-3;
        }
        if libm < f64::MIN_POSITIVE {
            return (ours - libm).abs() <= 2.0 * 4.9e-324;
        }
        (ours - libm).abs() <= tol * libm
    }

    fn check(x: [f64; 4]) -> std::result::Result<(), TestCaseError> {
        let ours = exp4(Portable, x);
        for j in 0..4 {
            prop_assert!(
                close(ours[j], x[j].exp(), 1e-15),
                "exp({}) = {} against {}",
                x[j],
                ours[j],
                x[j].exp()
            );
        }
        #[cfg(target_arch = "x86_64")]
        if let Some(v3) = pulp::x86::V3::try_new() {
            let avx = v3.vectorize(|| exp4(v3, x));
            for j in 0..4 {
                prop_assert_eq!(avx[j].to_bits(), ours[j].to_bits(), "AVX2 at {}", x[j]);
            }
        }
        Ok(())
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(2000))]

        /// The curves' range (Thelen's exponents are within ±50).
        #[test]
        fn exp_is_libm_s_on_the_curves_range(x in proptest::array::uniform4(-50.0..50.0f64)) {
            check(x)?;
        }

        /// The whole range, overflow and gradual underflow included.
        #[test]
        fn exp_is_libm_s_everywhere(x in proptest::array::uniform4(-760.0..720.0f64)) {
            check(x)?;
        }
    }

    #[test]
    fn special_values() {
        let x = [0.0, -0.0, f64::NAN, f64::INFINITY];
        let e = exp4(Portable, x);
        assert_eq!(e[0], 1.0);
        assert_eq!(e[1], 1.0);
        assert!(e[2].is_nan());
        assert_eq!(e[3], f64::INFINITY);
        assert_eq!(
            exp4(Portable, [f64::NEG_INFINITY, -1e300, 1e300, 1.0])[..3],
            [0.0, 0.0, f64::INFINITY]
        );
        check([1.0, -1.0, 709.78, -745.0]).unwrap();
        check([1e-300, -1e-17, 0.5 * std::f64::consts::LN_2, -708.4]).unwrap();
    }
}
