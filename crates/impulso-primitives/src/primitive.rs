//! The excitation primitives as the model uses them: [`Primitive`] and [`PrimitiveSet`],
//! evaluated at any instant of a stance of any duration (only time-scaled, as the paper),
//! clamped to [0, 1], saved and loaded as JSON (contracts: `primitives.json`).

use crate::error::{PrimitivesError, Result};
use crate::fit::{FactorFit, GaussianFit, TwoGaussianFit};
use crate::gaussian::{Gaussian, Impulse, bell};
use crate::segments::FactorCurve;

/// An instant of a stance as a percentage of it, checked: `0 ≤ time ≤ duration`, both finite.
///
/// ```
/// use impulso_primitives::StancePhase;
/// let phase = StancePhase::new(0.3, 0.6).unwrap();
/// assert_eq!(phase.percent(), 50.0);
/// assert!(StancePhase::new(0.7, 0.6).is_err());
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StancePhase(f64);

impl StancePhase {
    /// The phase of `time` seconds after foot strike in a stance lasting `duration` seconds.
    /// Times up to 1e-9 of the duration beyond either end are taken as the end.
    pub fn new(time: f64, duration: f64) -> Result<Self> {
        if !(duration.is_finite() && duration > 0.0 && time.is_finite()) {
            return Err(PrimitivesError::OutsideStance { time, duration });
        }
        let slack = 1e-9 * duration;
        if time < -slack || time > duration + slack {
            return Err(PrimitivesError::OutsideStance { time, duration });
        }
        Ok(StancePhase((100.0 * time / duration).clamp(0.0, 100.0)))
    }

    /// A phase given in percent of stance, in [0, 100].
    pub fn from_percent(percent: f64) -> Result<Self> {
        Self::new(percent, 100.0)
    }

    /// The percentage of stance.
    pub fn percent(self) -> f64 {
        self.0
    }
}

/// Quality of a fit as stored with a primitive.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct FitSummary {
    /// R² against the factor.
    pub r2: f64,
    /// NRMSD against the factor.
    pub nrmsd: f64,
}

/// Why a factor is not one impulse, and what describes it.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct NotSingleImpulse {
    /// What the factor looks like, e.g. "bursts at both ends of stance (0 % and 100 %)".
    pub pattern: String,
    /// The best single Gaussian and its quality.
    pub single: Gaussian,
    /// Quality of the single Gaussian.
    pub single_fit: FitSummary,
    /// The two impulses that describe it (`s` is that of the two-impulse fit).
    pub two: [Impulse; 2],
    /// Baseline of the two-impulse fit.
    pub two_s: f64,
    /// Quality of the two-impulse fit.
    pub two_fit: FitSummary,
    /// True when this primitive evaluates the two-impulse curve; false when it keeps the
    /// single Gaussian of the paper's method.
    pub using_two: bool,
}

/// The averaged factor a primitive was fitted to, kept for plots and reports.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct FactorSummary {
    /// Percent of stance of each point.
    pub percent: Vec<f64>,
    /// Mean curve across stances.
    pub mean: Vec<f64>,
    /// Standard deviation across stances.
    pub sd: Vec<f64>,
    /// Number of stances.
    pub n_stances: usize,
}

/// One excitation primitive: `e(t) = clamp(h·exp(−(t − b)²/(2c²)) − s [+ second impulse], 0, 1)`,
/// `t` in % of stance.
///
/// ```
/// use impulso_primitives::{Primitive, StancePhase};
/// let xp = Primitive::gaussian("XP4", 0.9, 70.0, 10.0, 0.0);
/// // The same shape in a 0.6-s walking stance and a 0.25-s running stance.
/// let walk = xp.excitation(StancePhase::new(0.42, 0.6).unwrap());
/// let run = xp.excitation(StancePhase::new(0.175, 0.25).unwrap());
/// assert!((walk - 0.9).abs() < 1e-12 && (run - 0.9).abs() < 1e-12);
/// ```
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Primitive {
    /// The name (the factor's, e.g. `factor3`, or `XP1`).
    pub name: String,
    /// The paper's XPs this primitive stands for (e.g. `["XP1"]`), by dominant muscles.
    #[cfg_attr(
        feature = "serde",
        serde(default, skip_serializing_if = "Vec::is_empty")
    )]
    pub labels: Vec<String>,
    /// Peak height.
    pub h: f64,
    /// Centre, % of stance.
    pub b: f64,
    /// Width, % of stance.
    pub c: f64,
    /// Vertical shift.
    pub s: f64,
    /// A second impulse, only when a factor is described by two (see `not_single_impulse`).
    #[cfg_attr(
        feature = "serde",
        serde(default, skip_serializing_if = "Option::is_none")
    )]
    pub second: Option<Impulse>,
    /// R² of the curve evaluated here against its factor.
    pub r2: f64,
    /// NRMSD of the curve evaluated here against its factor.
    pub nrmsd: f64,
    /// Set when one Gaussian does not describe the factor.
    #[cfg_attr(
        feature = "serde",
        serde(default, skip_serializing_if = "Option::is_none")
    )]
    pub not_single_impulse: Option<NotSingleImpulse>,
    /// The averaged factor it was fitted to.
    #[cfg_attr(
        feature = "serde",
        serde(default, skip_serializing_if = "Option::is_none")
    )]
    pub factor: Option<FactorSummary>,
}

fn summary(fit: &GaussianFit) -> FitSummary {
    FitSummary {
        r2: fit.quality.r2,
        nrmsd: fit.quality.nrmsd,
    }
}

fn two_summary(fit: &TwoGaussianFit) -> FitSummary {
    FitSummary {
        r2: fit.quality.r2,
        nrmsd: fit.quality.nrmsd,
    }
}

impl Primitive {
    /// A single-Gaussian primitive with no fit record (R² and NRMSD NaN-free: set to 1 and 0).
    pub fn gaussian(name: impl Into<String>, h: f64, b: f64, c: f64, s: f64) -> Self {
        Primitive {
            name: name.into(),
            labels: Vec::new(),
            h,
            b,
            c,
            s,
            second: None,
            r2: 1.0,
            nrmsd: 0.0,
            not_single_impulse: None,
            factor: None,
        }
    }

    /// The primitive of a fitted factor. When one Gaussian does not describe it, the single
    /// Gaussian is kept (the paper's method) unless `use_two_impulses`, and the finding is
    /// recorded either way.
    pub fn from_fit(
        fit: &FactorFit,
        factor: Option<&FactorCurve>,
        percent: &[f64],
        use_two_impulses: bool,
    ) -> Self {
        let g = fit.single.gaussian;
        let mut primitive = Primitive {
            name: fit.name.clone(),
            labels: Vec::new(),
            h: g.h,
            b: g.b,
            c: g.c,
            s: g.s,
            second: None,
            r2: fit.single.quality.r2,
            nrmsd: fit.single.quality.nrmsd,
            not_single_impulse: None,
            factor: factor.map(|f| FactorSummary {
                percent: percent.to_vec(),
                mean: f.mean.clone(),
                sd: f.sd.clone(),
                n_stances: f.n_stances,
            }),
        };
        if let (Some(two), Some(pattern)) = (&fit.two, &fit.pattern) {
            let using_two = use_two_impulses;
            if using_two {
                let t = two.gaussians;
                primitive.h = t.first.h;
                primitive.b = t.first.b;
                primitive.c = t.first.c;
                primitive.s = t.s;
                primitive.second = Some(t.second);
                primitive.r2 = two.quality.r2;
                primitive.nrmsd = two.quality.nrmsd;
            }
            primitive.not_single_impulse = Some(NotSingleImpulse {
                pattern: pattern.clone(),
                single: g,
                single_fit: summary(&fit.single),
                two: [two.gaussians.first, two.gaussians.second],
                two_s: two.gaussians.s,
                two_fit: two_summary(two),
                using_two,
            });
        }
        primitive
    }

    /// `g(t)` unclamped, `t` in % of stance.
    #[inline]
    pub fn curve(&self, percent: f64) -> f64 {
        let mut g = self.h * bell(percent, self.b, self.c);
        if let Some(second) = &self.second {
            g += second.value(percent);
        }
        g - self.s
    }

    /// The excitation at `phase`, clamped to [0, 1].
    #[inline]
    pub fn excitation(&self, phase: StancePhase) -> f64 {
        self.curve(phase.percent()).clamp(0.0, 1.0)
    }

    /// True when this name or one of the labels is `name`.
    pub fn answers_to(&self, name: &str) -> bool {
        self.name == name || self.labels.iter().any(|l| l == name)
    }

    fn check(&self) -> Result<()> {
        let bad = |field: &str, value: f64, reason: &str| {
            Err(PrimitivesError::invalid(
                format!("{} of primitive '{}'", field, self.name),
                value,
                reason,
            ))
        };
        for (field, value) in [
            ("h", self.h),
            ("b", self.b),
            ("s", self.s),
            ("r2", self.r2),
            ("nrmsd", self.nrmsd),
        ] {
            if !value.is_finite() {
                return bad(field, value, "must be finite");
            }
        }
        if !(self.c.is_finite() && self.c > 0.0) {
            return bad("c", self.c, "must be positive (% of stance)");
        }
        if let Some(second) = &self.second
            && !(second.h.is_finite()
                && second.b.is_finite()
                && second.c.is_finite()
                && second.c > 0.0)
        {
            return bad(
                "second.c",
                second.c,
                "the second impulse must be finite with c > 0",
            );
        }
        Ok(())
    }
}

/// The primitives of one factorisation (contracts: `primitives.json`), names unique, values
/// finite, widths positive (checked on construction and when read).
///
/// ```
/// use impulso_primitives::{Primitive, PrimitiveSet, StancePhase};
/// let set = PrimitiveSet::new(vec![
///     Primitive::gaussian("XP1", 0.5, 10.0, 8.0, 0.0),
///     Primitive::gaussian("XP2", 0.7, 45.0, 9.0, 0.0),
/// ]).unwrap();
/// let json = serde_json::to_string(&set).unwrap();
/// let back: PrimitiveSet = serde_json::from_str(&json).unwrap();
/// assert_eq!(back, set);
/// let mut values = [0.0; 2];
/// set.evaluate(StancePhase::from_percent(45.0).unwrap(), &mut values);
/// assert!((values[1] - 0.7).abs() < 1e-12);
/// ```
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(try_from = "RawSet"))]
pub struct PrimitiveSet {
    primitives: Vec<Primitive>,
}

#[cfg(feature = "serde")]
#[derive(serde::Deserialize)]
struct RawSet {
    primitives: Vec<Primitive>,
}

#[cfg(feature = "serde")]
impl TryFrom<RawSet> for PrimitiveSet {
    type Error = PrimitivesError;
    fn try_from(raw: RawSet) -> Result<Self> {
        PrimitiveSet::new(raw.primitives)
    }
}

impl PrimitiveSet {
    /// A checked set.
    pub fn new(primitives: Vec<Primitive>) -> Result<Self> {
        if primitives.is_empty() {
            return Err(PrimitivesError::invalid(
                "primitives",
                0,
                "at least one primitive is needed",
            ));
        }
        for (i, p) in primitives.iter().enumerate() {
            p.check()?;
            if primitives[..i].iter().any(|q| q.name == p.name) {
                return Err(PrimitivesError::invalid(
                    "primitive name",
                    &p.name,
                    "names must be unique",
                ));
            }
        }
        Ok(PrimitiveSet { primitives })
    }

    /// The primitives, in order.
    pub fn primitives(&self) -> &[Primitive] {
        &self.primitives
    }

    /// Number of primitives.
    pub fn len(&self) -> usize {
        self.primitives.len()
    }

    /// Always false: a set has at least one primitive.
    pub fn is_empty(&self) -> bool {
        self.primitives.is_empty()
    }

    /// Index of the primitive named `name`, or else of the first labelled `name` (an XP).
    pub fn index_of(&self, name: &str) -> Option<usize> {
        self.primitives
            .iter()
            .position(|p| p.name == name)
            .or_else(|| self.primitives.iter().position(|p| p.answers_to(name)))
    }

    /// Every name and label, for error messages.
    pub fn names_and_labels(&self) -> String {
        self.primitives
            .iter()
            .map(|p| {
                if p.labels.is_empty() {
                    p.name.clone()
                } else {
                    format!("{} ({})", p.name, p.labels.join(", "))
                }
            })
            .collect::<Vec<_>>()
            .join(", ")
    }

    /// Sets the XP labels of the primitive named `name`.
    pub fn set_labels(&mut self, name: &str, labels: Vec<String>) -> Result<()> {
        let available = self.names_and_labels();
        let p = self
            .primitives
            .iter_mut()
            .find(|p| p.name == name)
            .ok_or_else(|| PrimitivesError::UnknownPrimitive {
                module: "labels".into(),
                primitive: name.into(),
                available,
            })?;
        p.labels = labels;
        Ok(())
    }

    /// Every primitive's excitation at `phase`, into `out` (one value per primitive, in order;
    /// extra entries of `out` are left alone).
    #[inline]
    pub fn evaluate(&self, phase: StancePhase, out: &mut [f64]) {
        for (o, p) in out.iter_mut().zip(&self.primitives) {
            *o = p.excitation(phase);
        }
    }
}
