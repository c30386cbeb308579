//! The Thelen (2003) curves exactly as OpenSim 4.6 implements them in `Thelen2003Muscle`
//! (`calcfal`, `calcfpe`, `calcfse`, and the force–velocity relation that `calcdlceN` defines
//! as velocity from force, inverted here in closed form).

use crate::{HillError, Result};

/// The constants of OpenSim's `Thelen2003Muscle` (property names in the doc of each field;
/// with the `serde` feature they read and write under those names).
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(
    feature = "serde",
    derive(serde::Serialize, serde::Deserialize),
    serde(deny_unknown_fields)
)]
pub struct Thelen2003Parameters {
    /// `FmaxTendonStrain`: tendon strain at maximum isometric force (> 0).
    #[cfg_attr(feature = "serde", serde(rename = "FmaxTendonStrain"))]
    pub fmax_tendon_strain: f64,
    /// `FmaxMuscleStrain`: passive fibre strain at maximum isometric force (> 0).
    #[cfg_attr(feature = "serde", serde(rename = "FmaxMuscleStrain"))]
    pub fmax_muscle_strain: f64,
    /// `KshapeActive`: width of the Gaussian active force–length curve (> 0).
    #[cfg_attr(feature = "serde", serde(rename = "KshapeActive"))]
    pub kshape_active: f64,
    /// `KshapePassive`: exponential shape of the passive curve (> 0).
    #[cfg_attr(feature = "serde", serde(rename = "KshapePassive"))]
    pub kshape_passive: f64,
    /// `Af`: force–velocity shape factor (> 0).
    #[cfg_attr(feature = "serde", serde(rename = "Af"))]
    pub af: f64,
    /// `Flen`: maximum normalised lengthening force (> 1).
    #[cfg_attr(feature = "serde", serde(rename = "Flen"))]
    pub flen: f64,
    /// `fv_linear_extrap_threshold`: fraction of `Flen` above which force–velocity is
    /// extrapolated linearly (> 1/`Flen`).
    pub fv_linear_extrap_threshold: f64,
}

impl Thelen2003Parameters {
    /// OpenSim 4.6's defaults for a new `Thelen2003Muscle`.
    pub const OPENSIM_DEFAULT: Thelen2003Parameters = Thelen2003Parameters {
        fmax_tendon_strain: 0.04,
        fmax_muscle_strain: 0.6,
        kshape_active: 0.45,
        kshape_passive: 5.0,
        af: 0.25,
        flen: 1.4,
        fv_linear_extrap_threshold: 0.95,
    };

    /// The values every muscle of `gait2392_thelen2003muscle.osim` uses.
    pub const GAIT2392: Thelen2003Parameters = Thelen2003Parameters {
        fmax_tendon_strain: 0.033,
        fmax_muscle_strain: 0.6,
        kshape_active: 0.5,
        kshape_passive: 4.0,
        af: 0.3,
        flen: 1.8,
        fv_linear_extrap_threshold: 0.95,
    };
}

/// The Thelen2003 curve set, validated, with its derived constants.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Thelen2003Curves {
    p: Thelen2003Parameters,
    toe_strain: f64,
    linear_stiffness: f64,
    toe_scale: f64,
    passive_scale: f64,
    eccentric_c: f64,
}

/// Tendon toe region constants of OpenSim's `calcfse`: `kToe = 3`, `Ftoe = 0.33`.
const K_TOE: f64 = 3.0;
const F_TOE: f64 = 33.0 / 100.0;

impl Thelen2003Curves {
    /// Validates the constants with OpenSim's own rules (`extendFinalizeFromProperties`).
    pub fn new(p: Thelen2003Parameters) -> Result<Self> {
        let check = |curve: &'static str, ok: bool, reason: &str| {
            if ok {
                Ok(())
            } else {
                Err(HillError::InvalidCurve {
                    curve,
                    reason: reason.to_string(),
                })
            }
        };
        let positive = |v: f64| v.is_finite() && v > 0.0;
        check(
            "thelen2003.FmaxTendonStrain",
            positive(p.fmax_tendon_strain),
            "must be > 0",
        )?;
        check(
            "thelen2003.FmaxMuscleStrain",
            positive(p.fmax_muscle_strain),
            "must be > 0",
        )?;
        check(
            "thelen2003.KshapeActive",
            positive(p.kshape_active),
            "must be > 0",
        )?;
        check(
            "thelen2003.KshapePassive",
            positive(p.kshape_passive),
            "must be > 0",
        )?;
        check("thelen2003.Af", positive(p.af), "must be > 0")?;
        check(
            "thelen2003.Flen",
            p.flen.is_finite() && p.flen > 1.0,
            "must be > 1",
        )?;
        check(
            "thelen2003.fv_linear_extrap_threshold",
            p.fv_linear_extrap_threshold.is_finite()
                && p.fv_linear_extrap_threshold > 1.0 / p.flen
                && p.fv_linear_extrap_threshold < 1.0,
            "must be in (1/Flen, 1)",
        )?;
        // OpenSim's closed forms (Thelen2003Muscle::calcfse): the paper's eToe = 0.609 e0 is
        // a rounded value of these.
        let e3 = 3.0_f64.exp();
        let e0 = p.fmax_tendon_strain;
        let toe_strain = (99.0 * e0 * e3) / (166.0 * e3 - 67.0);
        let linear_stiffness = (67.0 / 100.0) * 1.0 / (e0 - toe_strain);
        Ok(Thelen2003Curves {
            p,
            toe_strain,
            linear_stiffness,
            toe_scale: F_TOE / (K_TOE.exp() - 1.0),
            passive_scale: 1.0 / (p.kshape_passive.exp() - 1.0),
            eccentric_c: (2.0 + 2.0 / p.af) / (p.flen - 1.0),
        })
    }

    /// The constants.
    pub fn parameters(&self) -> Thelen2003Parameters {
        self.p
    }

    /// `calcfal`: `exp(−(l − 1)²/KshapeActive)` and its slope.
    #[inline]
    pub fn active_force_length(&self, l: f64) -> (f64, f64) {
        self.active_from(l, self.active_exponent(l).exp())
    }

    /// The exponent of [`Self::active_force_length`] at `l`.
    #[inline(always)]
    pub(crate) fn active_exponent(&self, l: f64) -> f64 {
        let d = l - 1.0;
        -(d * d) / self.p.kshape_active
    }

    /// [`Self::active_force_length`] at `l` from `e`, the exponential of its exponent.
    #[inline(always)]
    pub(crate) fn active_from(&self, l: f64, e: f64) -> (f64, f64) {
        let d = l - 1.0;
        (e, -2.0 * d / self.p.kshape_active * e)
    }

    /// `calcfpe`: `(exp(KshapePassive (l − 1)/FmaxMuscleStrain) − 1)/(exp(KshapePassive) − 1)`
    /// for `l > 1`, else 0; and its slope.
    #[inline]
    pub fn passive_force_length(&self, l: f64) -> (f64, f64) {
        let e = if l > 1.0 {
            self.passive_exponent(l).exp()
        } else {
            0.0
        };
        self.passive_from(l, e)
    }

    /// The exponent of [`Self::passive_force_length`] at `l` (used where `l > 1`).
    #[inline(always)]
    pub(crate) fn passive_exponent(&self, l: f64) -> f64 {
        self.passive_rate() * (l - 1.0)
    }

    #[inline(always)]
    fn passive_rate(&self) -> f64 {
        self.p.kshape_passive / self.p.fmax_muscle_strain
    }

    /// [`Self::passive_force_length`] at `l` from `e`, the exponential of its exponent
    /// (unused where `l ≤ 1`).
    #[inline(always)]
    pub(crate) fn passive_from(&self, l: f64, e: f64) -> (f64, f64) {
        if l > 1.0 {
            let k = self.passive_rate();
            ((e - 1.0) * self.passive_scale, k * e * self.passive_scale)
        } else {
            (0.0, 0.0)
        }
    }

    /// `calcfse`: exponential toe up to `eToe`, linear beyond, 0 when slack; and its slope,
    /// at tendon strain `x`.
    #[inline]
    pub fn tendon_force_strain(&self, x: f64) -> (f64, f64) {
        let e = if x > 0.0 && x <= self.toe_strain {
            self.tendon_exponent(x).exp()
        } else {
            0.0
        };
        self.tendon_from(x, e)
    }

    /// The exponent of [`Self::tendon_force_strain`]'s toe at strain `x` (used where
    /// `0 < x ≤ eToe`).
    #[inline(always)]
    pub(crate) fn tendon_exponent(&self, x: f64) -> f64 {
        K_TOE * x / self.toe_strain
    }

    /// [`Self::tendon_force_strain`] at `x` from `e`, the exponential of its toe's exponent
    /// (unused outside the toe).
    #[inline(always)]
    pub(crate) fn tendon_from(&self, x: f64, e: f64) -> (f64, f64) {
        if x > self.toe_strain {
            (
                self.linear_stiffness * (x - self.toe_strain) + F_TOE,
                self.linear_stiffness,
            )
        } else if x > 0.0 {
            (
                self.toe_scale * (e - 1.0),
                self.toe_scale * K_TOE / self.toe_strain * e,
            )
        } else {
            (0.0, 0.0)
        }
    }

    /// Force–velocity multiplier `f_V(ṽ, a)` and `∂f_V/∂ṽ`, the exact inverse of OpenSim's
    /// `calcdlceN` (Thelen 2003, Eqs. 6–7, with OpenSim's linear extrapolations), clamped at
    /// 0 as `calcfvInv` does. With `k = 0.25 + 0.75 a`:
    /// * `ṽ ≤ −k`: 0 (the concentric extrapolation crosses zero at `ṽ = −k`);
    /// * `−k < ṽ ≤ 0`: `(k + ṽ)/(k − ṽ/Af)`;
    /// * `0 < ṽ < ṽ₀`: `(c Flen ṽ + k)/(k + c ṽ)`, `c = (2 + 2/Af)/(Flen − 1)`;
    /// * `ṽ ≥ ṽ₀`: linear, continuing the eccentric branch from `f_V = threshold·Flen`.
    #[inline]
    pub fn force_velocity(&self, v: f64, activation: f64) -> (f64, f64) {
        let k = 0.25 + 0.75 * activation;
        let af = self.p.af;
        if v <= -k {
            return (0.0, 0.0);
        }
        if v <= 0.0 {
            let den = k - v / af;
            return ((k + v) / den, k * (1.0 + 1.0 / af) / (den * den));
        }
        let c = self.eccentric_c;
        let flen = self.p.flen;
        let f0 = self.p.fv_linear_extrap_threshold * flen;
        // Where the eccentric branch reaches f0, and its slope dv/df there (calcdlceN).
        let b0 = c * (flen - f0);
        let v0 = k * (f0 - 1.0) / b0;
        if v < v0 {
            let den = k + c * v;
            return ((c * flen * v + k) / den, c * k * (flen - 1.0) / (den * den));
        }
        let dv_df = k / b0 + k * (f0 - 1.0) * c / (b0 * b0);
        (f0 + (v - v0) / dv_df, 1.0 / dv_df)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// OpenSim's `calcdlceN` written out literally (velocity from `a`, `fal`, `a·fal·fv`).
    fn calc_dlce_n(p: &Thelen2003Parameters, a: f64, fal: f64, fm: f64) -> f64 {
        let afl = a * fal;
        let (af, flen, thr) = (p.af, p.flen, p.fv_linear_extrap_threshold);
        let asy_e = afl * flen;
        if fm > 0.0 && fm < asy_e * thr {
            let b = if fm <= afl {
                afl + fm / af
            } else {
                ((2.0 + 2.0 / af) * (afl * flen - fm)) / (flen - 1.0)
            };
            (0.25 + 0.75 * a) * (fm - afl) / b
        } else {
            let (fm0, b, db) = if fm <= 0.0 {
                (0.0, afl, 1.0 / af)
            } else {
                let fm0 = thr * asy_e;
                (
                    fm0,
                    ((2.0 + 2.0 / af) * (afl * flen - fm0)) / (flen - 1.0),
                    -(2.0 + 2.0 / af) / (flen - 1.0),
                )
            };
            let k = 0.25 + 0.75 * a;
            let dlce0 = k * (fm0 - afl) / b;
            let slope = k / b - (k * (fm0 - afl) / (b * b)) * db;
            dlce0 + slope * (fm - fm0)
        }
    }

    #[test]
    fn force_velocity_inverts_calc_dlce_n() {
        let c = Thelen2003Curves::new(Thelen2003Parameters::GAIT2392).unwrap();
        let p = c.parameters();
        for a in [0.01, 0.3, 1.0] {
            for fal in [0.4, 1.0] {
                for fv in [0.0, 0.05, 0.5, 0.99, 1.0, 1.2, 1.6, 1.75, 1.9, 2.5] {
                    let v = calc_dlce_n(&p, a, fal, a * fal * fv);
                    let (f, slope) = c.force_velocity(v, a);
                    assert!((f - fv).abs() < 1e-12, "a {a} fal {fal} fv {fv}: {f}");
                    // Slope against a central difference.
                    let h = 1e-7;
                    let fd =
                        (c.force_velocity(v + h, a).0 - c.force_velocity(v - h, a).0) / (2.0 * h);
                    // (Thelen's curve has a kink at v = 0, where fv = 1.)
                    if fv > 0.0 && fv != 1.0 {
                        assert!(
                            (slope - fd).abs() < 1e-5 * (1.0 + fd.abs()),
                            "{slope} vs {fd}"
                        );
                    }
                }
            }
        }
        assert_eq!(c.force_velocity(-5.0, 0.5), (0.0, 0.0));
        assert_eq!(c.force_velocity(0.0, 0.5).0, 1.0);
    }

    #[test]
    fn slopes_match_finite_differences() {
        let c = Thelen2003Curves::new(Thelen2003Parameters::OPENSIM_DEFAULT).unwrap();
        let h = 1e-7;
        for x in [0.3, 0.9, 1.05, 1.4] {
            for f in [
                Thelen2003Curves::active_force_length,
                Thelen2003Curves::passive_force_length,
            ] {
                let fd = (f(&c, x + h).0 - f(&c, x - h).0) / (2.0 * h);
                assert!((f(&c, x).1 - fd).abs() < 1e-6 * (1.0 + fd.abs()));
            }
        }
        for x in [0.001, 0.01, 0.03, 0.05] {
            let fd = (c.tendon_force_strain(x + h).0 - c.tendon_force_strain(x - h).0) / (2.0 * h);
            assert!((c.tendon_force_strain(x).1 - fd).abs() < 1e-5 * (1.0 + fd.abs()));
        }
        // The tendon carries F_max at FmaxTendonStrain.
        assert!((c.tendon_force_strain(0.04).0 - 1.0).abs() < 1e-12);
        assert_eq!(c.tendon_force_strain(-0.01), (0.0, 0.0));
    }

    #[test]
    fn invalid_constants_are_rejected() {
        let mut p = Thelen2003Parameters::OPENSIM_DEFAULT;
        p.flen = 1.0;
        assert!(
            Thelen2003Curves::new(p)
                .unwrap_err()
                .to_string()
                .contains("Flen")
        );
        let mut p = Thelen2003Parameters::OPENSIM_DEFAULT;
        p.fv_linear_extrap_threshold = 0.5;
        assert!(Thelen2003Curves::new(p).is_err());
        let mut p = Thelen2003Parameters::OPENSIM_DEFAULT;
        p.af = f64::NAN;
        assert!(Thelen2003Curves::new(p).is_err());
    }
}
