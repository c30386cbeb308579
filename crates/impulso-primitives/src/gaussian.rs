//! The paper's Eq. 1, `g(t) = h·exp(−(t − b)²/(2c²)) − s`, and sums of such impulses.

/// `exp(−(t − b)²/(2c²))`, the unit bell. One expression for every caller, so that a value
/// computed in pieces (per impulse) and one computed at once agree bit for bit.
#[inline]
pub(crate) fn bell(t: f64, b: f64, c: f64) -> f64 {
    let d = t - b;
    (-(d * d) / (2.0 * c * c)).exp()
}

/// One impulse `h·exp(−(t − b)²/(2c²))`, `t` in % of stance.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Impulse {
    /// Peak height.
    pub h: f64,
    /// Centre of the peak, % of stance.
    pub b: f64,
    /// Width of the bell (its standard deviation), % of stance.
    pub c: f64,
}

impl Impulse {
    /// The impulse at `t` (% of stance).
    #[inline]
    pub fn value(&self, t: f64) -> f64 {
        self.h * bell(t, self.b, self.c)
    }
}

/// The paper's primitive, Eq. 1: `g(t) = h·exp(−(t − b)²/(2c²)) − s`, `t` in % of stance.
///
/// ```
/// use impulso_primitives::Gaussian;
/// let g = Gaussian { h: 0.8, b: 40.0, c: 10.0, s: 0.05 };
/// assert!((g.value(40.0) - 0.75).abs() < 1e-12);
/// assert!((g.value(50.0) - (0.8 * (-0.5f64).exp() - 0.05)).abs() < 1e-12);
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Gaussian {
    /// Peak height.
    pub h: f64,
    /// Centre of the peak, % of stance.
    pub b: f64,
    /// Width of the bell, % of stance.
    pub c: f64,
    /// Vertical shift (subtracted).
    pub s: f64,
}

impl Gaussian {
    /// `g(t)`, unclamped.
    #[inline]
    pub fn value(&self, t: f64) -> f64 {
        self.h * bell(t, self.b, self.c) - self.s
    }

    /// The impulse part `(h, b, c)`.
    pub fn impulse(&self) -> Impulse {
        Impulse {
            h: self.h,
            b: self.b,
            c: self.c,
        }
    }
}

/// Two impulses over one baseline: `h₁·e₁(t) + h₂·e₂(t) − s`; what describes a factor with two
/// bursts (e.g. one at each end of stance) that one Gaussian cannot.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct TwoGaussians {
    /// The earlier impulse (smaller `b`).
    pub first: Impulse,
    /// The later impulse.
    pub second: Impulse,
    /// Vertical shift (subtracted).
    pub s: f64,
}

impl TwoGaussians {
    /// The curve at `t`, unclamped.
    #[inline]
    pub fn value(&self, t: f64) -> f64 {
        self.first.value(t) + self.second.value(t) - self.s
    }
}
