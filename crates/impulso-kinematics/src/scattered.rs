//! Fitting from the poses of a trial (OpenSim MuscleAnalysis lengths and moment arms).
//!
//! Users of models this toolkit cannot compute exactly (wrapping surfaces, a scaled subject
//! they only have OpenSim results for) often hold MuscleAnalysis outputs: `l_mt(t)` and
//! `r_i(t)` along their trials. Those are *scattered* samples: a gait trial traces a thin tube
//! through the 4-D space of hip and knee angles, and a tensor spline over a box has many
//! coefficients no sample reaches, so interpolation is not possible and plain least squares is
//! singular. What is sound:
//!
//! * use the moment arms as data too: each frame gives the length and its `D` derivatives
//!   (`∂l/∂q_i = −r_i`), which fixes the spline across the tube, not only along it;
//! * fit by penalised least squares (P-splines, Eilers & Marx 1996): minimise
//!
//!   ```text
//!   (1/N) Σ_t [ (S(q_t) − l_t)² + w Σ_i (∂_i S(q_t) + r_{t,i})² ]
//!     + λ (1/K) Σ_i Σ_lines ‖ (6/h_i²) Δ²_i c ‖²
//!   ```
//!
//!   over the `K` coefficients, where `Δ²_i` are second differences of the coefficients along
//!   axis `i` (≈ `h_i²/6 · ∂²S/∂q_i²`, so the penalty is the mean squared curvature, in
//!   (m/rad²)²). Where there are data they dominate; where there are none the spline continues
//!   with the least curvature, smoothly;
//! * on a box that is the range of the trial plus a margin, so that the intervals are spent
//!   where the data are, and poses outside it are clamped *and reported*.
//!
//! The result is accurate for poses like those of the trial (the tests: RMS below 0.1 mm on
//! held-out strides of the same walk) and only plausible elsewhere: for other movements, fit on
//! a grid from the model ([`crate::fit_grid`]). The normal equations are dense (`K ≤ 8192`,
//! e.g. 4 DOFs × 6 intervals) and solved by Cholesky (faer).

use faer::linalg::solvers::Solve as _;
use faer::{Mat, Side};
use rayon::prelude::*;

use impulso_core::TimeSeries;
use impulso_core::ids::{DofSet, Identity, MtuSet, gait2392};

use crate::axis::{Axis, Basis};
use crate::error::{KinematicsError, Result, ensure_finite};
use crate::piecewise::{PiecewiseSpline, locate, split_axis, tile};
use crate::set::{MtuKinematics, MtuSpline};
use crate::tensor::{MAX_DIMS, TensorSpline, n_coefficients, strides};
use crate::trial::poses;

/// The most coefficients of one MTU in a scattered fit (dense normal equations).
pub const MAX_SCATTERED_COEFFICIENTS: usize = 8192;

/// Lengths and moment arms of MTUs at the poses of a trial.
#[derive(Debug, Clone, PartialEq)]
pub struct TrialSamples {
    dofs: DofSet,
    mtus: MtuSet,
    n_frames: usize,
    /// Frame-major poses, radians.
    poses: Vec<f64>,
    /// Frame-major lengths, metres.
    lengths: Vec<f64>,
    /// `moment_arms[(f * n_mtus + m) * n_dofs + d]`, metres.
    moment_arms: Vec<f64>,
}

impl TrialSamples {
    /// Builds samples from a lengths series (one column per MTU, metres), one moment arm series
    /// per DOF (`(DOF name, series)`, one column per MTU, metres; as MuscleAnalysis writes
    /// them) and the joint angles (`angles`: a column per DOF, any of its names; degree columns
    /// converted). The moment arms and the angles are interpolated at the times of the lengths
    /// when their time axes differ. The DOFs are those of the moment arm series.
    pub fn from_series(
        lengths: &TimeSeries,
        moment_arms: &[(String, TimeSeries)],
        angles: &TimeSeries,
    ) -> Result<Self> {
        let known = gait2392::dofs();
        let dofs = DofSet::new(
            moment_arms
                .iter()
                .map(|(d, _)| known.find(d).cloned().unwrap_or_else(|| Identity::new(d)))
                .collect(),
        )?;
        let known_mtus = gait2392::mtus();
        let mtus = MtuSet::new(
            lengths
                .names()
                .iter()
                .map(|m| {
                    known_mtus
                        .find(m)
                        .cloned()
                        .unwrap_or_else(|| Identity::new(m))
                })
                .collect(),
        )?;
        let time = lengths.time();
        let aligned = |s: &TimeSeries| -> Result<TimeSeries> {
            let same = s.len() == time.len()
                && s.time()
                    .iter()
                    .zip(time)
                    .all(|(a, b)| (a - b).abs() <= 1e-9);
            Ok(if same {
                s.clone()
            } else {
                s.resample_at(time)?
            })
        };
        let all: Vec<usize> = (0..dofs.len()).collect();
        let poses = poses(&aligned(angles)?, &dofs, &all)?;
        let (n_frames, n_mtus, n_dofs) = (time.len(), mtus.len(), dofs.len());
        let mut arms = vec![0.0; n_frames * n_mtus * n_dofs];
        for (d, (_, series)) in moment_arms.iter().enumerate() {
            let series = aligned(series)?;
            for (m, name) in lengths.names().iter().enumerate() {
                let column = series.column(name)?;
                for (f, &r) in column.iter().enumerate() {
                    arms[(f * n_mtus + m) * n_dofs + d] = r;
                }
            }
        }
        let mut flat = vec![0.0; n_frames * n_mtus];
        for m in 0..n_mtus {
            for (f, &l) in lengths.column_at(m).iter().enumerate() {
                flat[f * n_mtus + m] = l;
            }
        }
        Ok(TrialSamples {
            dofs,
            mtus,
            n_frames,
            poses,
            lengths: flat,
            moment_arms: arms,
        })
    }

    /// The DOFs (those with moment arms).
    pub fn dofs(&self) -> &DofSet {
        &self.dofs
    }

    /// The MTUs.
    pub fn mtus(&self) -> &MtuSet {
        &self.mtus
    }

    /// Number of frames.
    pub fn n_frames(&self) -> usize {
        self.n_frames
    }

    /// A subset of the frames, `keep(f)` true for those kept (e.g. a calibration part).
    pub fn frames_where(&self, keep: impl Fn(usize) -> bool) -> TrialSamples {
        let (nm, nd) = (self.mtus.len(), self.dofs.len());
        let kept: Vec<usize> = (0..self.n_frames).filter(|&f| keep(f)).collect();
        let pick = |v: &[f64], width: usize| -> Vec<f64> {
            kept.iter()
                .flat_map(|&f| v[f * width..(f + 1) * width].iter().copied())
                .collect()
        };
        TrialSamples {
            dofs: self.dofs.clone(),
            mtus: self.mtus.clone(),
            n_frames: kept.len(),
            poses: pick(&self.poses, nd),
            lengths: pick(&self.lengths, nm),
            moment_arms: pick(&self.moment_arms, nm * nd),
        }
    }

    /// The DOFs MTU `m` spans: those whose moment arm exceeds `tolerance` (metres) in
    /// magnitude at some frame.
    pub fn spans(&self, m: usize, tolerance: f64) -> Vec<usize> {
        let (nm, nd) = (self.mtus.len(), self.dofs.len());
        (0..nd)
            .filter(|&d| {
                (0..self.n_frames)
                    .any(|f| self.moment_arms[(f * nm + m) * nd + d].abs() > tolerance)
            })
            .collect()
    }
}

/// Settings of [`fit_scattered`]; checked by [`ScatteredOptions::check`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ScatteredOptions {
    /// Intervals per DOF over the box, for splines of 1, 2, 3 and 4 DOFs (default
    /// `[12, 10, 6, 4]`: the 4-D splines are the costly ones, `(n + 3)⁴` coefficients).
    pub intervals: [usize; MAX_DIMS],
    /// Margin added on each side of the range of each DOF, as a fraction of that range
    /// (default 0.1).
    pub margin: f64,
    /// Smallest half-width of the box of a DOF, radians (default 0.05, about 3°), so that a DOF
    /// that hardly moves still gets a usable axis.
    pub min_half_width: f64,
    /// The curvature penalty λ (rad⁴; default 1e-5).
    pub smoothing: f64,
    /// Weight `w` of the moment arm residuals against the length residuals (default 1).
    pub moment_arm_weight: f64,
    /// A DOF is spanned by an MTU when the magnitude of its moment arm exceeds this at some
    /// frame, metres (default 1e-5).
    pub span_tolerance: f64,
    /// Find the angles where an MTU's length jumps (conditional path points) and split its
    /// spline there (default true; see [`detect_breaks`]).
    pub detect_breaks: bool,
    /// A jump of the length between two frames beyond what the moment arms explain, larger than
    /// this (metres, default 2e-5), marks a switch.
    pub jump_tolerance: f64,
}

impl Default for ScatteredOptions {
    fn default() -> Self {
        ScatteredOptions {
            intervals: [12, 10, 6, 4],
            margin: 0.1,
            min_half_width: 0.05,
            smoothing: 1e-5,
            moment_arm_weight: 1.0,
            span_tolerance: 1e-5,
            detect_breaks: true,
            jump_tolerance: 2e-5,
        }
    }
}

impl ScatteredOptions {
    /// Checks every field, naming the first invalid one and its valid range.
    pub fn check(&self) -> Result<()> {
        let positive = |name: &str, v: f64, zero_ok: bool| {
            if v.is_finite() && (v > 0.0 || (zero_ok && v == 0.0)) {
                Ok(())
            } else {
                Err(KinematicsError::invalid(
                    name,
                    v,
                    if zero_ok {
                        "must be finite and ≥ 0"
                    } else {
                        "must be finite and > 0"
                    },
                ))
            }
        };
        for (d, &n) in self.intervals.iter().enumerate() {
            let k = (n + 3).saturating_pow(d as u32 + 1);
            if n == 0 || k > MAX_SCATTERED_COEFFICIENTS {
                return Err(KinematicsError::invalid(
                    format!("intervals of {}-DOF splines", d + 1),
                    n,
                    format!(
                        "need ≥ 1 and (n + 3)^{} ≤ {MAX_SCATTERED_COEFFICIENTS}",
                        d + 1
                    ),
                ));
            }
        }
        positive("margin", self.margin, true)?;
        positive("min_half_width", self.min_half_width, false)?;
        positive("smoothing", self.smoothing, false)?;
        positive("moment_arm_weight", self.moment_arm_weight, true)?;
        positive("span_tolerance", self.span_tolerance, false)?;
        positive("jump_tolerance", self.jump_tolerance, false)
    }
}

/// How well a scattered fit matches its own samples.
#[derive(Debug, Clone, PartialEq)]
pub struct FitResidual {
    /// The MTU.
    pub mtu: String,
    /// RMS of the length residuals, metres.
    pub length_rms: f64,
    /// RMS of the moment arm residuals over the spanned DOFs, metres.
    pub moment_arm_rms: f64,
}

/// The result of [`fit_scattered`].
#[derive(Debug, Clone)]
pub struct ScatteredFit {
    /// The fitted set.
    pub kinematics: MtuKinematics,
    /// Residuals per MTU on the samples fitted.
    pub residuals: Vec<FitResidual>,
}

/// Fits one spline per MTU of `samples` by penalised least squares on its lengths and moment
/// arms (see the module). The MTUs are fitted in parallel.
pub fn fit_scattered(samples: &TrialSamples, options: &ScatteredOptions) -> Result<ScatteredFit> {
    options.check()?;
    if samples.n_frames == 0 {
        return Err(KinematicsError::invalid(
            "trial samples",
            "0 frames",
            "need at least one frame",
        ));
    }
    let nd = samples.dofs.len();
    for (i, v) in samples.poses.iter().enumerate() {
        ensure_finite(*v, || {
            format!(
                "pose, DOF '{}' at frame {}",
                samples.dofs[i % nd].name,
                i / nd
            )
        })?;
    }
    let axes: Vec<Axis> = (0..nd)
        .map(|d| {
            let column = (0..samples.n_frames).map(|f| samples.poses[f * nd + d]);
            let (lo, hi) = column.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), q| {
                (a.min(q), b.max(q))
            });
            let pad = options.margin * (hi - lo);
            let (mid, half) = (
                0.5 * (lo + hi),
                (0.5 * (hi - lo) + pad).max(options.min_half_width),
            );
            Axis::new(mid - half, mid + half, 1)
        })
        .collect::<Result<_>>()?;
    let fits: Vec<(MtuSpline, FitResidual)> = (0..samples.mtus.len())
        .into_par_iter()
        .map(|m| fit_one(samples, m, &axes, options))
        .collect::<Result<_>>()?;
    let (splines, residuals) = fits.into_iter().unzip();
    let source = format!(
        "penalised least squares on {} frames of lengths and moment arms, intervals {:?} (1-4 DOFs), λ = {:e}",
        samples.n_frames, options.intervals, options.smoothing
    );
    Ok(ScatteredFit {
        kinematics: MtuKinematics::new(
            samples.dofs.clone(),
            samples.mtus.clone(),
            splines,
            source,
        )?,
        residuals,
    })
}

/// Frames on each side of a break, at least, for it to be used.
const MIN_FRAMES_PER_SIDE: usize = 5;

fn fit_one(
    samples: &TrialSamples,
    m: usize,
    all_axes: &[Axis],
    options: &ScatteredOptions,
) -> Result<(MtuSpline, FitResidual)> {
    let name = samples.mtus[m].name.clone();
    let span = samples.spans(m, options.span_tolerance);
    if span.is_empty() || span.len() > MAX_DIMS {
        return Err(KinematicsError::Fit {
            mtu: name,
            reason: format!(
                "it spans {} DOFs (moment arms above tolerance); 1 to {MAX_DIMS} are needed",
                span.len()
            ),
        });
    }
    let nd = samples.dofs.len();
    let frames: Vec<usize> = (0..samples.n_frames).collect();
    let breaks = if options.detect_breaks {
        detect_breaks(samples, m, &span, options.jump_tolerance)
    } else {
        Vec::new()
    };
    let per_axis = span
        .iter()
        .map(|&d| {
            let column = |f: &usize| samples.poses[f * nd + d];
            let cuts: Vec<f64> = breaks
                .iter()
                .filter(|(dof, b)| {
                    let below = frames.iter().filter(|f| column(f) < *b).count();
                    *dof == d
                        && below >= MIN_FRAMES_PER_SIDE
                        && frames.len() - below >= MIN_FRAMES_PER_SIDE
                })
                .map(|(_, b)| *b)
                .collect();
            let (lo, hi) = (all_axes[d].lower(), all_axes[d].upper());
            split_axis(
                Axis::new(lo, hi, options.intervals[span.len() - 1])?,
                &cuts,
                2,
            )
        })
        .collect::<Result<Vec<_>>>()?;
    let (counts, tiles) = tile(&per_axis);
    let cuts: Vec<Vec<f64>> = per_axis
        .iter()
        .map(|subs| subs[1..].iter().map(|s| s.axis.lower()).collect())
        .collect();
    let mut members = vec![Vec::new(); tiles.len()];
    let mut q = [0.0; MAX_DIMS];
    for &f in &frames {
        for (i, &d) in span.iter().enumerate() {
            q[i] = samples.poses[f * nd + d];
        }
        members[locate(&cuts, &counts, &q[..span.len()])].push(f);
    }
    let pieces = tiles
        .iter()
        .zip(&members)
        .map(|(tile, frames)| {
            let axes: Vec<Axis> = tile.iter().map(|s| s.axis).collect();
            fit_piece(samples, m, &span, axes, frames, options).map_err(|reason| {
                KinematicsError::Fit {
                    mtu: name.clone(),
                    reason,
                }
            })
        })
        .collect::<Result<Vec<_>>>()?;
    let spline = PiecewiseSpline::new(counts, pieces)?;
    let residual = residuals(samples, m, &span, &spline, name)?;
    Ok((MtuSpline { dofs: span, spline }, residual))
}

/// Where MTU `m`'s length jumps: between frames `t` and `t + 1` the length changes by
/// `Δl`, while its moment arms account for `−½ Σ_i (r_{t,i} + r_{t+1,i}) Δq_i` (trapezoidal;
/// smooth paths leave a residual of order `Δq³`). Each residual above `tolerance` is a crossing
/// of a switch, which lies between `q_t` and `q_{t+1}` of the switching DOF. The break is put
/// where most crossing intervals of one DOF overlap (the middle of their intersection); the
/// crossings it explains are removed and the search repeats, so a DOF may get several breaks.
/// A stationary DOF cannot be mistaken for the switching one: its intervals are too narrow to
/// overlap across strides.
pub fn detect_breaks(
    samples: &TrialSamples,
    m: usize,
    span: &[usize],
    tolerance: f64,
) -> Vec<(usize, f64)> {
    let (nm, nd) = (samples.mtus.len(), samples.dofs.len());
    let q = |f: usize, d: usize| samples.poses[f * nd + d];
    let r = |f: usize, d: usize| samples.moment_arms[(f * nm + m) * nd + d];
    let mut crossings: Vec<usize> = (0..samples.n_frames.saturating_sub(1))
        .filter(|&t| {
            let dl = samples.lengths[(t + 1) * nm + m] - samples.lengths[t * nm + m];
            let predicted: f64 = span
                .iter()
                .map(|&d| -0.5 * (r(t, d) + r(t + 1, d)) * (q(t + 1, d) - q(t, d)))
                .sum();
            (dl - predicted).abs() > tolerance
        })
        .collect();
    let mut breaks = Vec::new();
    while crossings.len() >= 2 {
        // The (DOF, angle) covered by the most crossing intervals.
        let mut best: Option<(usize, usize, f64, f64)> = None; // (coverage, dof, lo, hi)
        for &d in span {
            let intervals: Vec<(f64, f64)> = crossings
                .iter()
                .map(|&t| (q(t, d).min(q(t + 1, d)), q(t, d).max(q(t + 1, d))))
                .collect();
            for &(start, _) in &intervals {
                let covering: Vec<&(f64, f64)> = intervals
                    .iter()
                    .filter(|(a, b)| *a <= start && start <= *b)
                    .collect();
                let lo = covering
                    .iter()
                    .map(|c| c.0)
                    .fold(f64::NEG_INFINITY, f64::max);
                let hi = covering.iter().map(|c| c.1).fold(f64::INFINITY, f64::min);
                if best.is_none_or(|b| covering.len() > b.0) {
                    best = Some((covering.len(), d, lo, hi));
                }
            }
        }
        let Some((coverage, d, lo, hi)) = best else {
            break;
        };
        if coverage < 2 {
            break;
        }
        let angle = 0.5 * (lo + hi);
        breaks.push((d, angle));
        crossings
            .retain(|&t| !(q(t, d).min(q(t + 1, d)) <= angle && angle <= q(t, d).max(q(t + 1, d))));
    }
    breaks
}

/// Fits one piece over `axes` to the frames `frames`; the error is a reason for the user.
fn fit_piece(
    samples: &TrialSamples,
    m: usize,
    span: &[usize],
    axes: Vec<Axis>,
    frames: &[usize],
    options: &ScatteredOptions,
) -> std::result::Result<TensorSpline, String> {
    let k = n_coefficients(&axes);
    let (nm, nd) = (samples.mtus.len(), samples.dofs.len());
    let nf = frames.len().max(1);
    let dims = span.len();
    let s = strides(&axes);
    let local = 4usize.pow(dims as u32);
    // Lower triangle of the normal matrix, column-major: normal[col * k + row], row ≥ col.
    let mut normal = vec![0.0; k * k];
    let mut rhs = vec![0.0; k];
    let mut index = vec![0usize; local];
    let mut rows = vec![0.0; local * (dims + 1)];
    let mut targets = [0.0; MAX_DIMS + 1];
    let weights = {
        let mut w = [options.moment_arm_weight / nf as f64; MAX_DIMS + 1];
        w[0] = 1.0 / nf as f64;
        w
    };
    let mut bases: Vec<Basis> = Vec::with_capacity(dims);
    for &f in frames {
        bases.clear();
        bases.extend(
            span.iter()
                .zip(&axes)
                .map(|(&d, a)| a.basis(samples.poses[f * nd + d])),
        );
        design_rows(&bases, &s, &mut index, &mut rows);
        targets[0] = samples.lengths[f * nm + m];
        for (i, &d) in span.iter().enumerate() {
            // ∂S/∂q = −r.
            targets[i + 1] = -samples.moment_arms[(f * nm + m) * nd + d];
        }
        for r in 0..=dims {
            let row = &rows[r * local..(r + 1) * local];
            let w = weights[r];
            for (p, &ap) in row.iter().enumerate() {
                if ap == 0.0 {
                    continue;
                }
                rhs[index[p]] += w * ap * targets[r];
                let wa = w * ap;
                let column = &mut normal[index[p] * k..(index[p] + 1) * k];
                for (q, &aq) in row.iter().enumerate().skip(p) {
                    column[index[q]] += wa * aq;
                }
            }
        }
    }
    add_curvature_penalty(&axes, &s, options.smoothing / k as f64, &mut normal);
    let matrix = Mat::<f64>::from_fn(k, k, |i, j| {
        if i >= j {
            normal[j * k + i]
        } else {
            normal[i * k + j]
        }
    });
    let factor = matrix.llt(Side::Lower).map_err(|e| {
        format!("the normal equations are not positive definite ({e:?}); raise the smoothing")
    })?;
    let solution = factor.solve(Mat::<f64>::from_fn(k, 1, |i, _| rhs[i]));
    let coefficients: Vec<f64> = (0..k).map(|i| solution[(i, 0)]).collect();
    TensorSpline::new(axes, coefficients).map_err(|e| e.to_string())
}

/// The global coefficient index of each of the `4^D` local terms and the design rows: row 0
/// the values `Π B`, row `1 + i` the derivatives along axis `i`.
fn design_rows(
    bases: &[Basis],
    strides: &[usize; MAX_DIMS],
    index: &mut [usize],
    rows: &mut [f64],
) {
    let dims = bases.len();
    let local = index.len();
    for (flat, idx) in index.iter_mut().enumerate() {
        let mut rest = flat;
        let mut global = 0;
        let mut value = 1.0;
        let mut own = [0usize; MAX_DIMS];
        for (i, b) in bases.iter().enumerate() {
            own[i] = rest % 4;
            rest /= 4;
            global += (b.first + own[i]) * strides[i];
            value *= b.value[own[i]];
        }
        *idx = global;
        rows[flat] = value;
        for i in 0..dims {
            let mut v = bases[i].slope[own[i]];
            for (j, b) in bases.iter().enumerate() {
                if j != i {
                    v *= b.value[own[j]];
                }
            }
            rows[(i + 1) * local + flat] = v;
        }
    }
}

/// Adds `weight · Σ_i ‖(6/h_i²) Δ²_i c‖²` to the lower triangle of `normal`.
fn add_curvature_penalty(
    axes: &[Axis],
    strides: &[usize; MAX_DIMS],
    weight: f64,
    normal: &mut [f64],
) {
    let k = normal.len().isqrt();
    for (i, axis) in axes.iter().enumerate() {
        let scale = 6.0 / (axis.step() * axis.step());
        let w = weight * scale * scale;
        let n = axis.n_coefficients();
        for start in 0..k {
            // `start` is the first of three neighbours along axis i.
            let along = (start / strides[i]) % n;
            if along + 2 >= n {
                continue;
            }
            let idx = [start, start + strides[i], start + 2 * strides[i]];
            let v = [1.0, -2.0, 1.0];
            for p in 0..3 {
                for q in 0..=p {
                    normal[idx[q] * k + idx[p]] += w * v[p] * v[q];
                }
            }
        }
    }
}

fn residuals(
    samples: &TrialSamples,
    m: usize,
    span: &[usize],
    spline: &PiecewiseSpline,
    mtu: String,
) -> Result<FitResidual> {
    let (nm, nd) = (samples.mtus.len(), samples.dofs.len());
    let (mut sl, mut sr) = (0.0, 0.0);
    let mut q = [0.0; MAX_DIMS];
    let mut g = [0.0; MAX_DIMS];
    for f in 0..samples.n_frames {
        for (i, &d) in span.iter().enumerate() {
            q[i] = samples.poses[f * nd + d];
        }
        let (v, _) = spline.evaluate(&q[..span.len()], &mut g)?;
        sl += (v - samples.lengths[f * nm + m]).powi(2);
        for (i, &d) in span.iter().enumerate() {
            sr += (g[i] + samples.moment_arms[(f * nm + m) * nd + d]).powi(2);
        }
    }
    let n = samples.n_frames as f64;
    Ok(FitResidual {
        mtu,
        length_rms: (sl / n).sqrt(),
        moment_arm_rms: (sr / (n * span.len() as f64)).sqrt(),
    })
}
