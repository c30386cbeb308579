//! Every MTU of a model at once: streaming one frame at a time, or a whole trial.

use impulso_core::TimeSeries;

use crate::{
    ActivationError, ActivationFilter, ActivationParameters, ElectromechanicalDelay, Result,
    Startup,
};

/// Relative tolerance when checking that a series' sample rate is the model's.
const RATE_TOLERANCE: f64 = 1e-6;

/// The activation models of several MTUs, in a fixed order.
///
/// [`ActivationSet::step`] advances every MTU by one sample without allocating;
/// [`ActivationSet::activate`] runs a whole trial of excitations (columns named by MTU) and
/// returns the activations on the delayed time axis `t + d`.
#[derive(Debug, Clone, PartialEq)]
pub struct ActivationSet {
    filters: Vec<ActivationFilter>,
}

impl ActivationSet {
    /// One filter per `(mtu, parameters)`, each validated (errors name the MTU and field).
    pub fn new<S: Into<String>>(
        mtus: impl IntoIterator<Item = (S, ActivationParameters)>,
        startup: Startup,
    ) -> Result<Self> {
        let filters = mtus
            .into_iter()
            .map(|(name, p)| ActivationFilter::new(name, p, startup))
            .collect::<Result<Vec<_>>>()?;
        Ok(ActivationSet { filters })
    }

    /// Number of MTUs.
    pub fn len(&self) -> usize {
        self.filters.len()
    }

    /// True with no MTU.
    pub fn is_empty(&self) -> bool {
        self.filters.is_empty()
    }

    /// The MTU names, in order.
    pub fn names(&self) -> impl Iterator<Item = &str> {
        self.filters.iter().map(ActivationFilter::mtu)
    }

    /// The filters, in order.
    pub fn filters(&self) -> &[ActivationFilter] {
        &self.filters
    }

    /// Mutable access to the filters (e.g. to change one MTU's parameters in a calibration).
    pub fn filters_mut(&mut self) -> &mut [ActivationFilter] {
        &mut self.filters
    }

    /// Every filter back to rest.
    pub fn reset(&mut self) {
        self.filters.iter_mut().for_each(ActivationFilter::reset);
    }

    /// One (delayed) excitation per MTU in, one activation per MTU out.
    pub fn step(&mut self, excitations: &[f64], activations: &mut [f64]) -> Result<()> {
        for (what, found) in [
            ("excitations", excitations.len()),
            ("activations", activations.len()),
        ] {
            if found != self.filters.len() {
                return Err(ActivationError::LengthMismatch {
                    what,
                    expected: self.filters.len(),
                    found,
                });
            }
        }
        for ((f, e), a) in self.filters.iter_mut().zip(excitations).zip(activations) {
            *a = f.step(*e)?;
        }
        Ok(())
    }

    /// Runs a whole trial from rest. `excitations` must be uniformly sampled at the delay's
    /// rate and have a column per MTU (other columns are ignored). The result has one column
    /// per MTU and time `t + d`: the activation at `t + d` is the filter's response to the
    /// excitation at `t`, as CEINMS logs it.
    pub fn activate(
        &mut self,
        excitations: &TimeSeries,
        delay: ElectromechanicalDelay,
    ) -> Result<TimeSeries> {
        let model_rate = delay.rate();
        match excitations.sample_rate() {
            Some(rate) if ((rate - model_rate) / model_rate).abs() <= RATE_TOLERANCE => {}
            found => {
                return Err(ActivationError::RateMismatch {
                    model_rate,
                    found: found.map_or("non-uniform sampling".into(), |r| format!("{r} Hz")),
                });
            }
        }
        self.reset();
        let mut columns = Vec::with_capacity(self.filters.len());
        for f in &mut self.filters {
            let e =
                excitations
                    .column(f.mtu())
                    .map_err(|_| ActivationError::MissingExcitation {
                        mtu: f.mtu().to_string(),
                        available: excitations.names().join(", "),
                    })?;
            let mut a = vec![0.0; e.len()];
            f.run(e, &mut a)?;
            columns.push(a);
        }
        let shift = delay.seconds();
        let time = excitations.time().iter().map(|t| t + shift).collect();
        let names = self.filters.iter().map(|f| f.mtu().to_string()).collect();
        Ok(TimeSeries::new(time, names, columns)?)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn set() -> ActivationSet {
        ActivationSet::new(
            [
                ("soleus_r", ActivationParameters::CEINMS_DEFAULT),
                ("tib_ant_r", ActivationParameters::new(-0.3, -0.4, -1.5)),
            ],
            Startup::Rest,
        )
        .unwrap()
    }

    #[test]
    fn invalid_parameters_name_the_mtu() {
        let err = ActivationSet::new(
            [("vas_lat_r", ActivationParameters::new(-0.5, -1.5, -0.5))],
            Startup::Rest,
        )
        .unwrap_err();
        assert_eq!(
            err.to_string(),
            "MTU 'vas_lat_r': invalid c2 = -1.5: must be in (-1, 0)"
        );
    }

    #[test]
    fn step_and_activate_agree() {
        let n = 50;
        let e0: Vec<f64> = (0..n).map(|i| 0.5 + 0.4 * (i as f64 * 0.2).sin()).collect();
        let e1: Vec<f64> = (0..n).map(|i| (i % 7) as f64 / 7.0).collect();
        let series = TimeSeries::uniform(
            0.0,
            100.0,
            vec!["tib_ant_r".into(), "extra".into(), "soleus_r".into()],
            vec![e1.clone(), e1.clone(), e0.clone()],
        )
        .unwrap();
        let mut s = set();
        let delay = ElectromechanicalDelay::from_seconds(0.01, 100.0).unwrap();
        let out = s.activate(&series, delay).unwrap();
        assert_eq!(out.names(), ["soleus_r", "tib_ant_r"]);
        assert!((out.time()[0] - 0.01).abs() < 1e-15);
        let mut streaming = set();
        let mut a = [0.0; 2];
        for i in 0..n {
            streaming.step(&[e0[i], e1[i]], &mut a).unwrap();
            assert_eq!(a[0], out.column("soleus_r").unwrap()[i]);
            assert_eq!(a[1], out.column("tib_ant_r").unwrap()[i]);
        }
        assert!(streaming.step(&[0.1], &mut a).is_err());
    }

    #[test]
    fn activate_checks_rate_and_columns() {
        let series =
            TimeSeries::uniform(0.0, 50.0, vec!["soleus_r".into()], vec![vec![0.1; 10]]).unwrap();
        let mut s = set();
        let delay = ElectromechanicalDelay::from_seconds(0.01, 100.0).unwrap();
        assert!(matches!(
            s.activate(&series, delay),
            Err(ActivationError::RateMismatch { .. })
        ));
        let delay = ElectromechanicalDelay::from_seconds(0.02, 50.0).unwrap();
        assert!(matches!(
            s.activate(&series, delay),
            Err(ActivationError::MissingExcitation { .. })
        ));
    }
}
