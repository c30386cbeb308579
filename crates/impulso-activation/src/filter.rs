//! The critically damped second-order recursive filter and one MTU's streaming state.

use crate::shape::ExponentialShape;
use crate::{ActivationError, ActivationParameters, PiecewiseShape, Result};

/// How the filter's two past outputs `u(t − 1)`, `u(t − 2)` are chosen when it starts.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Startup {
    /// CEINMS 0.9 (`ExponentialActivation::updateActivation`): the first two samples run with
    /// `u(−1) = u(−2) = 0`; before the third, both past outputs are replaced by the mean of the
    /// first two excitations, `(e(0) + e(1))/2`. Reproduces CEINMS's `Activations.sto`.
    #[default]
    Ceinms,
    /// The muscle at rest before the first sample: `u(−1) = u(−2) = 0` throughout.
    Rest,
    /// Steady state at the first excitation: `u(−1) = u(−2) = e(0)`, so a trial that starts
    /// mid-contraction has no start-up transient.
    Steady,
}

/// The non-linearity from neural activation `u` to activation `a` (CEINMS's
/// `<exponential/>` and `<piecewise/>`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum ActivationShape {
    /// `a = (e^{A·u} − 1)/(e^{A} − 1)`, `A ∈ (−3, 0]` ([`shape`](fn@crate::shape)).
    #[default]
    Exponential,
    /// Manal & Buchanan's logarithmic-then-linear curve, `A ∈ (0, 0.12]` ([`PiecewiseShape`]).
    Piecewise,
}

/// The non-linearity with its coefficients, computed once.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Nonlinearity {
    Exponential(ExponentialShape),
    Piecewise(PiecewiseShape),
}

impl Nonlinearity {
    fn new(mtu: &str, parameters: ActivationParameters, kind: ActivationShape) -> Result<Self> {
        parameters.validate_with(mtu, kind)?;
        Ok(match kind {
            ActivationShape::Exponential => {
                Nonlinearity::Exponential(ExponentialShape::new(parameters.shape_factor))
            }
            ActivationShape::Piecewise => {
                Nonlinearity::Piecewise(PiecewiseShape::new(mtu, parameters.shape_factor)?)
            }
        })
    }

    #[inline]
    fn eval(&self, u: f64) -> f64 {
        match self {
            Nonlinearity::Exponential(e) => e.eval(u),
            Nonlinearity::Piecewise(p) => p.eval(u),
        }
    }

    fn kind(&self) -> ActivationShape {
        match self {
            Nonlinearity::Exponential(_) => ActivationShape::Exponential,
            Nonlinearity::Piecewise(_) => ActivationShape::Piecewise,
        }
    }
}

/// One MTU's excitation → activation model, run one sample at a time.
///
/// `u(t) = α·e(t) − β1·u(t − 1) − β2·u(t − 2)` with `β1 = C1 + C2`, `β2 = C1·C2`,
/// `α = 1 + β1 + β2`, then `a(t) = shape(u(t), A)` (or the piecewise curve, see
/// [`ActivationFilter::with_shape`]). The electromechanical delay is not applied
/// here (see [`crate::ElectromechanicalDelay`]): feed `e(t − d)`. Excitations outside `[0, 1]`
/// are clamped, as CEINMS does ([`ActivationFilter::clamped_samples`] counts them); a NaN or
/// infinite excitation is an error. [`ActivationFilter::step`] allocates nothing.
#[derive(Debug, Clone, PartialEq)]
pub struct ActivationFilter {
    mtu: String,
    parameters: ActivationParameters,
    startup: Startup,
    nonlinearity: Nonlinearity,
    alpha: f64,
    beta1: f64,
    beta2: f64,
    u1: f64,
    u2: f64,
    first: f64,
    samples: usize,
    clamped: usize,
    neural_activation: f64,
    activation: f64,
}

impl ActivationFilter {
    /// Validates `parameters` for `mtu` (the error names the MTU and the field) and builds
    /// the filter at rest.
    pub fn new(
        mtu: impl Into<String>,
        parameters: ActivationParameters,
        startup: Startup,
    ) -> Result<Self> {
        Self::with_shape(mtu, parameters, startup, ActivationShape::Exponential)
    }

    /// [`ActivationFilter::new`] with the non-linearity `kind`; the shape factor is validated
    /// for it (`(−3, 0]` exponential, `(0, 0.12]` piecewise).
    pub fn with_shape(
        mtu: impl Into<String>,
        parameters: ActivationParameters,
        startup: Startup,
        kind: ActivationShape,
    ) -> Result<Self> {
        let mtu = mtu.into();
        let nonlinearity = Nonlinearity::new(&mtu, parameters, kind)?;
        let beta1 = parameters.c1 + parameters.c2;
        let beta2 = parameters.c1 * parameters.c2;
        Ok(ActivationFilter {
            mtu,
            parameters,
            startup,
            nonlinearity,
            alpha: 1.0 + beta1 + beta2,
            beta1,
            beta2,
            u1: 0.0,
            u2: 0.0,
            first: 0.0,
            samples: 0,
            clamped: 0,
            neural_activation: 0.0,
            activation: 0.0,
        })
    }

    /// The MTU's name.
    pub fn mtu(&self) -> &str {
        &self.mtu
    }

    /// The validated parameters.
    pub fn parameters(&self) -> ActivationParameters {
        self.parameters
    }

    /// The start-up rule.
    pub fn startup(&self) -> Startup {
        self.startup
    }

    /// The non-linearity.
    pub fn shape(&self) -> ActivationShape {
        self.nonlinearity.kind()
    }

    /// The filter coefficients `(α, β1, β2)`.
    pub fn coefficients(&self) -> (f64, f64, f64) {
        (self.alpha, self.beta1, self.beta2)
    }

    /// Replaces the parameters (validated) and resets the state, as CEINMS does when a
    /// calibration changes them.
    pub fn set_parameters(&mut self, parameters: ActivationParameters) -> Result<()> {
        let kind = self.nonlinearity.kind();
        parameters.validate_with(&self.mtu, kind)?;
        *self = ActivationFilter::with_shape(
            std::mem::take(&mut self.mtu),
            parameters,
            self.startup,
            kind,
        )?;
        Ok(())
    }

    /// Back to rest: no samples seen.
    pub fn reset(&mut self) {
        self.u1 = 0.0;
        self.u2 = 0.0;
        self.first = 0.0;
        self.samples = 0;
        self.clamped = 0;
        self.neural_activation = 0.0;
        self.activation = 0.0;
    }

    /// Feeds one (delayed) excitation sample and returns the activation `a(t)`.
    #[inline]
    pub fn step(&mut self, excitation: f64) -> Result<f64> {
        if !excitation.is_finite() {
            return Err(ActivationError::NonFiniteExcitation {
                mtu: self.mtu.clone(),
                index: self.samples,
                value: excitation,
            });
        }
        let e = if (0.0..=1.0).contains(&excitation) {
            excitation
        } else {
            self.clamped += 1;
            excitation.clamp(0.0, 1.0)
        };
        let (first, u1, u2) = self.past(e);
        let u = self.alpha * e - self.beta1 * u1 - self.beta2 * u2;
        self.first = first;
        self.u2 = u1;
        self.u1 = u;
        self.samples += 1;
        self.neural_activation = u;
        // Exactly, u stays in [0, 1] (unit DC gain, no overshoot for C1, C2 in (−1, 0)); fed
        // 1, the rounding of the recursion can leave it 1 ulp outside, which the activation
        // must not inherit (the MTU refuses a > 1).
        self.activation = self.nonlinearity.eval(u).clamp(0.0, 1.0);
        Ok(self.activation)
    }

    /// The start-up value and the past outputs `u(t − 1)`, `u(t − 2)` the next sample `e`
    /// (already clamped) runs with, by the start-up rule.
    #[inline]
    fn past(&self, e: f64) -> (f64, f64, f64) {
        match (self.startup, self.samples) {
            (Startup::Ceinms, 0) => (e, self.u1, self.u2),
            (Startup::Ceinms, 1) => (0.5 * (self.first + e), self.u1, self.u2),
            (Startup::Ceinms, 2) => (self.first, self.first, self.first),
            (Startup::Steady, 0) => (self.first, e, e),
            _ => (self.first, self.u1, self.u2),
        }
    }

    /// The activation [`ActivationFilter::step`]`(excitation)` would return, without changing
    /// the state (what an optimisation of this sample's excitation evaluates). The excitation
    /// is clamped to `[0, 1]`; a NaN gives NaN. Allocates nothing.
    #[inline]
    pub fn preview(&self, excitation: f64) -> f64 {
        let e = excitation.clamp(0.0, 1.0);
        let (_, u1, u2) = self.past(e);
        let u = self.alpha * e - self.beta1 * u1 - self.beta2 * u2;
        self.nonlinearity.eval(u).clamp(0.0, 1.0)
    }

    /// Runs the filter over `excitation` (already delayed), writing `activation`; continues
    /// from the current state. Allocates nothing.
    pub fn run(&mut self, excitation: &[f64], activation: &mut [f64]) -> Result<()> {
        if excitation.len() != activation.len() {
            return Err(ActivationError::LengthMismatch {
                what: "activation output",
                expected: excitation.len(),
                found: activation.len(),
            });
        }
        for (e, a) in excitation.iter().zip(activation.iter_mut()) {
            *a = self.step(*e)?;
        }
        Ok(())
    }

    /// The last neural activation `u(t)`.
    pub fn neural_activation(&self) -> f64 {
        self.neural_activation
    }

    /// The last activation `a(t)`.
    pub fn activation(&self) -> f64 {
        self.activation
    }

    /// Samples fed since the start (or the last reset).
    pub fn samples(&self) -> usize {
        self.samples
    }

    /// How many of them were outside `[0, 1]` and clamped.
    pub fn clamped_samples(&self) -> usize {
        self.clamped
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::shape;

    fn filter(startup: Startup) -> ActivationFilter {
        ActivationFilter::new("m", ActivationParameters::new(-0.6, -0.4, -1.0), startup).unwrap()
    }

    #[test]
    fn preview_is_the_next_step_without_changing_the_state() {
        for startup in [Startup::Ceinms, Startup::Rest, Startup::Steady] {
            let mut f = filter(startup);
            for (k, &e) in [0.3, 0.9, 0.1, 1.4, -0.2, 0.6, 0.6].iter().enumerate() {
                let before = f.clone();
                let peek = f.preview(e);
                assert_eq!(f, before, "{startup:?} sample {k}");
                assert_eq!(peek, f.step(e).unwrap(), "{startup:?} sample {k}");
            }
        }
    }

    #[test]
    fn recursion_by_hand() {
        // α = 1 + β1 + β2 with β1 = −1, β2 = 0.24.
        let mut f = filter(Startup::Rest);
        let (alpha, b1, b2) = f.coefficients();
        assert!((alpha - 0.24).abs() < 1e-15 && (b1 + 1.0).abs() < 1e-15);
        let e = [0.5, 0.2, 0.9, 0.0];
        let (mut u1, mut u2) = (0.0, 0.0);
        for &x in &e {
            let u = alpha * x - b1 * u1 - b2 * u2;
            let a = f.step(x).unwrap();
            assert!((f.neural_activation() - u).abs() < 1e-15);
            assert!((a - shape(u, -1.0)).abs() < 1e-15);
            (u2, u1) = (u1, u);
        }
    }

    #[test]
    fn ceinms_startup_resets_history_to_the_mean_of_two_samples() {
        let mut f = filter(Startup::Ceinms);
        let (alpha, b1, b2) = f.coefficients();
        f.step(0.4).unwrap();
        f.step(0.2).unwrap();
        f.step(0.7).unwrap();
        let mean = 0.3;
        assert!((f.neural_activation() - (alpha * 0.7 - (b1 + b2) * mean)).abs() < 1e-15);
    }

    #[test]
    fn full_excitation_never_takes_the_activation_past_one() {
        // With these coefficients (found by proptest in impulso-model) the recursion, fed 1,
        // rounds to 1 + 1 ulp from the third sample on: the activation must not.
        let parameters = ActivationParameters::new(-0.21629717353334985, -0.139971372456678, 0.0);
        let mut f = ActivationFilter::new("med_gas_r", parameters, Startup::Ceinms).unwrap();
        let mut above = false;
        for e in [1.0; 5] {
            let a = f.step(e).unwrap();
            above |= f.neural_activation() > 1.0;
            assert!((0.0..=1.0).contains(&a), "activation {a}");
        }
        // The test means something only if the recursion itself overshoots.
        assert!(
            above,
            "the recursion no longer overshoots: pick other coefficients"
        );
    }

    #[test]
    fn steady_startup_has_no_transient() {
        let mut f = filter(Startup::Steady);
        for _ in 0..5 {
            f.step(0.35).unwrap();
            assert!((f.neural_activation() - 0.35).abs() < 1e-15);
        }
    }

    #[test]
    fn clamps_out_of_range_and_rejects_nan() {
        let mut f = filter(Startup::Rest);
        f.step(1.5).unwrap();
        f.step(-0.1).unwrap();
        assert_eq!(f.clamped_samples(), 2);
        let err = f.step(f64::NAN).unwrap_err();
        assert!(matches!(
            err,
            ActivationError::NonFiniteExcitation { index: 2, .. }
        ));
        let mut out = [0.0; 2];
        assert!(f.run(&[0.1, 0.2, 0.3], &mut out).is_err());
        f.reset();
        assert_eq!((f.samples(), f.activation()), (0, 0.0));
    }

    #[test]
    fn set_parameters_validates_and_resets() {
        let mut f = filter(Startup::Rest);
        f.step(0.5).unwrap();
        assert!(
            f.set_parameters(ActivationParameters::new(0.5, -0.5, -1.0))
                .is_err()
        );
        f.set_parameters(ActivationParameters::new(-0.3, -0.3, -2.0))
            .unwrap();
        assert_eq!(f.samples(), 0);
        assert_eq!(f.mtu(), "m");
        assert_eq!(f.parameters().shape_factor, -2.0);
    }
}
