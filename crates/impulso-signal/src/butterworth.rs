//! Butterworth design in second-order sections, step for step as `scipy.signal.butter(N, Wn,
//! btype, fs=fs, output='sos')` computes it, so that the sections agree to rounding:
//!
//! 1. analog prototype: poles `p_m = −exp(iπm/(2N))`, `m = −N+1, −N+3, …, N−1`, no zeros, gain 1;
//! 2. pre-warping of the cut-offs, `ω = 4·tan(π·W/2)` with `W = f_c/(f_s/2)`;
//! 3. frequency transformation (low-pass `s → s/ω`, high-pass `s → ω/s`, band-pass
//!    `s → (s² + ω₀²)/(s·B)`, band-stop `s → s·B/(s² + ω₀²)`, `ω₀ = √(ω₁ω₂)`, `B = ω₂ − ω₁`);
//! 4. bilinear transform `s = 4(z − 1)/(z + 1)`;
//! 5. pole–zero pairing into sections (scipy's `zpk2sos`, `pairing='nearest'`): the pole
//!    closest to the unit circle goes with its nearest zero into the *last* section, and so on;
//!    the gain goes into the first section.

use crate::complex::Complex;
use crate::error::{Result, SignalError};
use crate::sos::{SecondOrderSections, Section};

/// Which frequencies a filter passes, with its cut-off(s) in Hz.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Band {
    /// Passes below `cutoff_hz`.
    LowPass {
        /// −3 dB frequency, Hz.
        cutoff_hz: f64,
    },
    /// Passes above `cutoff_hz`.
    HighPass {
        /// −3 dB frequency, Hz.
        cutoff_hz: f64,
    },
    /// Passes between `low_hz` and `high_hz`.
    BandPass {
        /// Lower −3 dB frequency, Hz.
        low_hz: f64,
        /// Upper −3 dB frequency, Hz.
        high_hz: f64,
    },
    /// Stops between `low_hz` and `high_hz` (e.g. mains hum).
    BandStop {
        /// Lower −3 dB frequency, Hz.
        low_hz: f64,
        /// Upper −3 dB frequency, Hz.
        high_hz: f64,
    },
}

impl Band {
    /// The cut-offs with the names used in error messages.
    fn cutoffs(&self) -> Vec<(&'static str, f64)> {
        match *self {
            Band::LowPass { cutoff_hz } => vec![("low-pass cut-off", cutoff_hz)],
            Band::HighPass { cutoff_hz } => vec![("high-pass cut-off", cutoff_hz)],
            Band::BandPass { low_hz, high_hz } => vec![
                ("band-pass lower cut-off", low_hz),
                ("band-pass upper cut-off", high_hz),
            ],
            Band::BandStop { low_hz, high_hz } => vec![
                ("band-stop lower cut-off", low_hz),
                ("band-stop upper cut-off", high_hz),
            ],
        }
    }
}

/// A validated Butterworth filter and its second-order sections.
///
/// `order` is scipy's `N`: a band-pass or band-stop of order `N` has `2N` poles (`N` sections),
/// a low-pass or high-pass `N` poles (`⌈N/2⌉` sections).
#[derive(Debug, Clone, PartialEq)]
pub struct Butterworth {
    order: usize,
    band: Band,
    sample_rate_hz: f64,
    sections: SecondOrderSections,
}

impl Butterworth {
    /// Highest order accepted (orders 1–8 are checked against scipy).
    pub const MAX_ORDER: usize = 24;

    /// Designs the filter; rejects an order outside `1..=MAX_ORDER`, a non-positive or
    /// non-finite sample rate or cut-off, a cut-off at or above Nyquist and `low ≥ high`.
    pub fn new(order: usize, band: Band, sample_rate_hz: f64) -> Result<Self> {
        check_order("filter order", order)?;
        if !(sample_rate_hz.is_finite() && sample_rate_hz > 0.0) {
            return Err(SignalError::invalid(
                "sample rate",
                sample_rate_hz,
                "must be a positive number of samples per second",
            ));
        }
        let nyquist_hz = sample_rate_hz / 2.0;
        for (name, cutoff) in band.cutoffs() {
            check_cutoff(name, cutoff, sample_rate_hz)?;
            debug_assert!(cutoff < nyquist_hz);
        }
        if let Band::BandPass { low_hz, high_hz } | Band::BandStop { low_hz, high_hz } = band
            && low_hz >= high_hz
        {
            return Err(SignalError::invalid(
                "band edges",
                format!("{low_hz}–{high_hz} Hz"),
                "the lower cut-off must be below the upper one",
            ));
        }
        let sections = design(order, band, sample_rate_hz)?;
        Ok(Butterworth {
            order,
            band,
            sample_rate_hz,
            sections,
        })
    }

    /// A low-pass of `order` with −3 dB at `cutoff_hz`.
    pub fn low_pass(order: usize, cutoff_hz: f64, sample_rate_hz: f64) -> Result<Self> {
        Self::new(order, Band::LowPass { cutoff_hz }, sample_rate_hz)
    }

    /// A high-pass of `order` with −3 dB at `cutoff_hz`.
    pub fn high_pass(order: usize, cutoff_hz: f64, sample_rate_hz: f64) -> Result<Self> {
        Self::new(order, Band::HighPass { cutoff_hz }, sample_rate_hz)
    }

    /// A band-pass of `order` (scipy's `N`) between `low_hz` and `high_hz`.
    pub fn band_pass(order: usize, low_hz: f64, high_hz: f64, sample_rate_hz: f64) -> Result<Self> {
        Self::new(order, Band::BandPass { low_hz, high_hz }, sample_rate_hz)
    }

    /// A band-stop of `order` (scipy's `N`) between `low_hz` and `high_hz`.
    pub fn band_stop(order: usize, low_hz: f64, high_hz: f64, sample_rate_hz: f64) -> Result<Self> {
        Self::new(order, Band::BandStop { low_hz, high_hz }, sample_rate_hz)
    }

    /// The order (scipy's `N`).
    pub fn order(&self) -> usize {
        self.order
    }

    /// The band and its cut-offs.
    pub fn band(&self) -> Band {
        self.band
    }

    /// The sample rate the filter is designed for, Hz.
    pub fn sample_rate_hz(&self) -> f64 {
        self.sample_rate_hz
    }

    /// The second-order sections.
    pub fn sections(&self) -> &SecondOrderSections {
        &self.sections
    }

    /// The second-order sections, by value.
    pub fn into_sections(self) -> SecondOrderSections {
        self.sections
    }
}

/// Checks a filter order.
pub(crate) fn check_order(name: &str, order: usize) -> Result<()> {
    if (1..=Butterworth::MAX_ORDER).contains(&order) {
        Ok(())
    } else {
        Err(SignalError::invalid(
            name,
            order,
            format!("must be between 1 and {}", Butterworth::MAX_ORDER),
        ))
    }
}

/// Checks a cut-off frequency: positive, finite and below Nyquist.
pub(crate) fn check_cutoff(name: &str, cutoff_hz: f64, sample_rate_hz: f64) -> Result<()> {
    if !(cutoff_hz.is_finite() && cutoff_hz > 0.0) {
        return Err(SignalError::invalid(
            name,
            cutoff_hz,
            "must be a positive frequency in Hz",
        ));
    }
    let nyquist_hz = sample_rate_hz / 2.0;
    if cutoff_hz >= nyquist_hz {
        return Err(SignalError::AboveNyquist {
            name: name.to_string(),
            cutoff_hz,
            nyquist_hz,
            sample_rate_hz,
        });
    }
    Ok(())
}

/// Zeros, poles and gain of a transfer function.
struct Zpk {
    zeros: Vec<Complex>,
    poles: Vec<Complex>,
    gain: f64,
}

impl Zpk {
    fn degree(&self) -> usize {
        self.poles.len() - self.zeros.len()
    }
}

fn product(values: &[Complex], f: impl Fn(Complex) -> Complex) -> Complex {
    values.iter().fold(Complex::real(1.0), |acc, &v| acc * f(v))
}

/// The analog Butterworth prototype with cut-off 1 rad/s (scipy's `buttap`).
fn prototype(order: usize) -> Zpk {
    let n = order as f64;
    let poles = (0..order)
        .map(|j| {
            let m = -n + 1.0 + 2.0 * j as f64;
            // numpy evaluates `1j·π·m / (2N)` as a complex division: a product with 1/(2N).
            -Complex::from_angle(std::f64::consts::PI * m * (1.0 / (2.0 * n)))
        })
        .collect();
    Zpk {
        zeros: Vec::new(),
        poles,
        gain: 1.0,
    }
}

/// Shifts a pair of band edges `±√(c² − ω₀²)` around `c` (the band transformations).
fn split(values: &[Complex], wo: f64) -> Vec<Complex> {
    let shift = |c: Complex| (c * c - Complex::real(wo * wo)).sqrt();
    let plus = values.iter().map(|&c| c + shift(c));
    let minus = values.iter().map(|&c| c - shift(c));
    plus.chain(minus).collect()
}

fn transform(proto: Zpk, band: Band, sample_rate_hz: f64) -> Zpk {
    let nyquist = sample_rate_hz / 2.0;
    // scipy normalises to Nyquist, then pre-warps with fs = 2.
    let warp = |f: f64| 4.0 * (std::f64::consts::PI * (f / nyquist) / 2.0).tan();
    let degree = proto.degree();
    match band {
        Band::LowPass { cutoff_hz } => {
            let wo = warp(cutoff_hz);
            Zpk {
                zeros: proto.zeros.iter().map(|z| z.scale(wo)).collect(),
                poles: proto.poles.iter().map(|p| p.scale(wo)).collect(),
                gain: proto.gain * wo.powi(degree as i32),
            }
        }
        Band::HighPass { cutoff_hz } => {
            let wo = Complex::real(warp(cutoff_hz));
            let mut zeros: Vec<Complex> = proto.zeros.iter().map(|&z| wo / z).collect();
            zeros.extend(std::iter::repeat_n(Complex::ZERO, degree));
            let gain =
                proto.gain * (product(&proto.zeros, |z| -z) / product(&proto.poles, |p| -p)).re;
            Zpk {
                zeros,
                poles: proto.poles.iter().map(|&p| wo / p).collect(),
                gain,
            }
        }
        Band::BandPass { low_hz, high_hz } => {
            let (w1, w2) = (warp(low_hz), warp(high_hz));
            let (bw, wo) = (w2 - w1, (w1 * w2).sqrt());
            let half = |c: &Complex| c.scale(bw).scale(0.5);
            let mut zeros = split(&proto.zeros.iter().map(half).collect::<Vec<_>>(), wo);
            zeros.extend(std::iter::repeat_n(Complex::ZERO, degree));
            Zpk {
                zeros,
                poles: split(&proto.poles.iter().map(half).collect::<Vec<_>>(), wo),
                gain: proto.gain * bw.powi(degree as i32),
            }
        }
        Band::BandStop { low_hz, high_hz } => {
            let (w1, w2) = (warp(low_hz), warp(high_hz));
            let (bw, wo) = (w2 - w1, (w1 * w2).sqrt());
            let invert = |c: &Complex| Complex::real(bw / 2.0) / *c;
            let mut zeros = split(&proto.zeros.iter().map(invert).collect::<Vec<_>>(), wo);
            zeros.extend(std::iter::repeat_n(Complex::new(0.0, wo), degree));
            zeros.extend(std::iter::repeat_n(Complex::new(0.0, -wo), degree));
            let gain =
                proto.gain * (product(&proto.zeros, |z| -z) / product(&proto.poles, |p| -p)).re;
            Zpk {
                zeros,
                poles: split(&proto.poles.iter().map(invert).collect::<Vec<_>>(), wo),
                gain,
            }
        }
    }
}

/// The bilinear transform with `fs = 2` (scipy's `bilinear_zpk` as `iirfilter` calls it).
fn bilinear(analog: Zpk) -> Zpk {
    let fs2 = Complex::real(4.0);
    let degree = analog.degree();
    let map = |s: &Complex| (fs2 + *s) / (fs2 - *s);
    let mut zeros: Vec<Complex> = analog.zeros.iter().map(map).collect();
    zeros.extend(std::iter::repeat_n(Complex::real(-1.0), degree));
    let gain = analog.gain
        * (product(&analog.zeros, |z| fs2 - z) / product(&analog.poles, |p| fs2 - p)).re;
    Zpk {
        zeros,
        poles: analog.poles.iter().map(map).collect(),
        gain,
    }
}

fn design(order: usize, band: Band, sample_rate_hz: f64) -> Result<SecondOrderSections> {
    let digital = bilinear(transform(prototype(order), band, sample_rate_hz));
    zpk_to_sections(digital)
}

/// Relative tolerance for realness and conjugate matching (scipy: `100·eps`).
const PAIR_TOLERANCE: f64 = 100.0 * f64::EPSILON;

/// Splits roots into one representative of each conjugate pair (positive imaginary part,
/// sorted by real part then imaginary part) followed by the real roots (sorted), as scipy's
/// `_cplxreal`.
fn conjugate_pairs(mut roots: Vec<Complex>) -> Result<Vec<Complex>> {
    roots.sort_by(|a, b| {
        a.re.total_cmp(&b.re)
            .then(a.im.abs().total_cmp(&b.im.abs()))
    });
    let (real, complex): (Vec<Complex>, Vec<Complex>) = roots
        .into_iter()
        .partition(|z| z.im.abs() <= PAIR_TOLERANCE * z.abs());
    let mut upper: Vec<Complex> = complex.iter().copied().filter(|z| z.im > 0.0).collect();
    let mut lower: Vec<Complex> = complex.iter().copied().filter(|z| z.im < 0.0).collect();
    let unpaired = || {
        SignalError::invalid(
            "filter design",
            "roots",
            "a complex root has no conjugate (internal error)",
        )
    };
    if upper.len() != lower.len() {
        return Err(unpaired());
    }
    // Runs of (nearly) equal real part are ordered by imaginary magnitude.
    let mut start = 0;
    while start < upper.len() {
        let mut stop = start + 1;
        while stop < upper.len()
            && upper[stop].re - upper[stop - 1].re <= PAIR_TOLERANCE * upper[stop - 1].abs()
        {
            stop += 1;
        }
        for chunk in [&mut upper[start..stop], &mut lower[start..stop]] {
            chunk.sort_by(|a, b| a.im.abs().total_cmp(&b.im.abs()));
        }
        start = stop;
    }
    let mut out = Vec::with_capacity(upper.len() + real.len());
    for (u, l) in upper.iter().zip(&lower) {
        if (*u - l.conj()).abs() > PAIR_TOLERANCE * l.abs() {
            return Err(unpaired());
        }
        out.push((*u + l.conj()).scale(0.5));
    }
    out.extend(real.iter().map(|z| Complex::real(z.re)));
    Ok(out)
}

#[derive(Clone, Copy, PartialEq)]
enum Kind {
    Real,
    Complex,
    Any,
}

/// Index of the root in `roots` of the given kind nearest to `to` (first of equals).
fn nearest(roots: &[Complex], to: Complex, kind: Kind) -> Option<usize> {
    roots
        .iter()
        .enumerate()
        .filter(|(_, z)| match kind {
            Kind::Real => z.is_real(),
            Kind::Complex => !z.is_real(),
            Kind::Any => true,
        })
        .map(|(i, z)| (i, (*z - to).abs()))
        .fold(None, |best: Option<(usize, f64)>, (i, d)| match best {
            Some((_, bd)) if bd <= d => best,
            _ => Some((i, d)),
        })
        .map(|(i, _)| i)
}

/// Index of the pole closest to the unit circle among those `accept`ed (first of equals).
fn worst(poles: &[Complex], accept: impl Fn(&Complex) -> bool) -> Option<usize> {
    poles
        .iter()
        .enumerate()
        .filter(|(_, p)| accept(p))
        .map(|(i, p)| (i, (1.0 - p.abs()).abs()))
        .fold(None, |best: Option<(usize, f64)>, (i, d)| match best {
            Some((_, bd)) if bd <= d => best,
            _ => Some((i, d)),
        })
        .map(|(i, _)| i)
}

/// Coefficients `[1, c1, c2]` of the monic polynomial with the given (at most two) roots,
/// right-aligned as scipy's `_single_zpksos` places them.
fn polynomial(roots: &[Complex]) -> [f64; 3] {
    let mut coef = [Complex::real(1.0), Complex::ZERO, Complex::ZERO];
    let mut len = 1;
    for &r in roots {
        // Multiply by (x − r).
        let mut next = [Complex::ZERO; 3];
        for i in 0..len {
            next[i] = next[i] + coef[i];
            next[i + 1] = next[i + 1] + coef[i] * (-r);
        }
        coef = next;
        len += 1;
    }
    let mut out = [0.0; 3];
    for i in 0..len {
        out[3 - len + i] = coef[i].re;
    }
    out
}

fn section(zeros: &[Complex], poles: &[Complex]) -> Section {
    let b = polynomial(zeros);
    let a = polynomial(poles);
    Section { b, a }
}

/// scipy's `zpk2sos(z, p, k, pairing='nearest')` for a digital filter.
fn zpk_to_sections(zpk: Zpk) -> Result<SecondOrderSections> {
    let Zpk {
        mut zeros,
        mut poles,
        gain,
    } = zpk;
    let n = zeros.len().max(poles.len());
    zeros.resize(n, Complex::ZERO);
    poles.resize(n, Complex::ZERO);
    let n_sections = n.div_ceil(2);
    if n % 2 == 1 {
        zeros.push(Complex::ZERO);
        poles.push(Complex::ZERO);
    }
    let mut z = conjugate_pairs(zeros)?;
    let mut p = conjugate_pairs(poles)?;
    let internal = || {
        SignalError::invalid(
            "filter design",
            "pairing",
            "no root left to pair (internal error)",
        )
    };
    let mut sections = vec![
        Section {
            b: [1.0, 0.0, 0.0],
            a: [1.0, 0.0, 0.0]
        };
        n_sections
    ];
    let count_real = |v: &[Complex]| v.iter().filter(|c| c.is_real()).count();
    for si in (0..n_sections).rev() {
        let p1 = p.remove(worst(&p, |_| true).ok_or_else(internal)?);
        if p1.is_real() && count_real(&p) == 0 {
            // The last real pole: a first-order section (padded with a root at the origin).
            let z1 = z.remove(nearest(&z, p1, Kind::Real).ok_or_else(internal)?);
            sections[si] = section(&[z1, Complex::ZERO], &[p1, Complex::ZERO]);
        } else if p.len() + 1 == z.len()
            && !p1.is_real()
            && count_real(&p) == 1
            && count_real(&z) == 1
        {
            // Keep the one real zero for the one real pole: pair with a complex zero.
            let z1 = z.remove(nearest(&z, p1, Kind::Complex).ok_or_else(internal)?);
            sections[si] = section(&[z1, z1.conj()], &[p1, p1.conj()]);
        } else {
            let p2 = if p1.is_real() {
                p.remove(worst(&p, |c| c.is_real()).ok_or_else(internal)?)
            } else {
                p1.conj()
            };
            sections[si] = match nearest(&z, p1, Kind::Any) {
                None => section(&[], &[p1, p2]),
                Some(i) => {
                    let z1 = z.remove(i);
                    if !z1.is_real() {
                        section(&[z1, z1.conj()], &[p1, p2])
                    } else if let Some(j) = nearest(&z, p1, Kind::Real) {
                        let z2 = z.remove(j);
                        section(&[z1, z2], &[p1, p2])
                    } else {
                        section(&[z1], &[p1, p2])
                    }
                }
            };
        }
    }
    for b in &mut sections[0].b {
        *b *= gain;
    }
    SecondOrderSections::new(sections)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn second_order_low_pass_matches_closed_form() {
        // butter(2, 0.5) = [0.29289322, 0.58578644, 0.29289322, 1, 0, 0.17157288] (scipy docs).
        let f = Butterworth::low_pass(2, 25.0, 100.0).unwrap();
        let rows = f.sections().rows();
        assert_eq!(rows.len(), 1);
        let expected = [
            0.292_893_218_813_452_4,
            0.585_786_437_626_904_9,
            0.292_893_218_813_452_4,
            1.0,
            0.0,
            0.171_572_875_253_809_9,
        ];
        for (a, b) in rows[0].iter().zip(expected) {
            assert!((a - b).abs() < 1e-15, "{a} vs {b}");
        }
    }

    #[test]
    fn section_counts() {
        for order in 1..=8 {
            let lp = Butterworth::low_pass(order, 10.0, 1000.0).unwrap();
            assert_eq!(lp.sections().len(), order.div_ceil(2));
            let bp = Butterworth::band_pass(order, 30.0, 450.0, 2000.0).unwrap();
            assert_eq!(bp.sections().len(), order);
            let bs = Butterworth::band_stop(order, 45.0, 55.0, 2000.0).unwrap();
            assert_eq!(bs.sections().len(), order);
        }
    }

    #[test]
    fn rejects_bad_settings() {
        assert!(matches!(
            Butterworth::low_pass(4, 50.0, 100.0),
            Err(SignalError::AboveNyquist { .. })
        ));
        assert!(matches!(
            Butterworth::band_pass(4, 30.0, 1000.0, 2000.0),
            Err(SignalError::AboveNyquist { .. })
        ));
        let err = Butterworth::low_pass(0, 5.0, 100.0).unwrap_err();
        assert_eq!(
            err.to_string(),
            format!(
                "invalid filter order = 0: must be between 1 and {}",
                Butterworth::MAX_ORDER
            )
        );
        assert!(Butterworth::band_pass(4, 450.0, 30.0, 2000.0).is_err());
        assert!(Butterworth::low_pass(4, f64::NAN, 100.0).is_err());
        assert!(Butterworth::low_pass(4, 5.0, -1.0).is_err());
        assert!(Butterworth::high_pass(4, 0.0, 100.0).is_err());
    }
}
