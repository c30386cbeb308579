//! MINPACK's `lmdif` (Levenberg–Marquardt with a forward-difference Jacobian) for one
//! residual of one variable (m = n = 1), step by step as MINPACK takes it, in the standard
//! form and in the variant OpenSim 4.6 ships (`OpenSim/Common/Lmdif.cpp`, read; written
//! anew), which `WrapTorus::findClosestPoint` uses.
//!
//! For m = n = 1 the QR factorisation of the 1×1 Jacobian `J` is `R = −J`, `Qᵀf = −f`, the
//! column norm `|J|`; mode 1 scales `x` by `D = max` of the `|J|` seen so far. Each outer
//! iteration computes `J`, then inner iterations solve for the Levenberg–Marquardt parameter
//! (`lmpar`, with `qrsolv`'s Givens rotation) within the step bound `Δ`, try `x + p`, and
//! compare the actual reduction `1 − (‖f₁‖/‖f‖)²` with the predicted one: ratio ≤ 0.25 shrinks
//! `Δ`, ≥ 0.75 (or `par = 0`) sets it to `2‖Dp‖`, ≥ 1e-4 accepts the step. It stops on
//! `ftol` (both reductions), `xtol` (`Δ ≤ xtol·‖Dx‖`), `maxfev`, the machine-precision
//! tests, or a zero gradient (`gtol`).
//!
//! OpenSim's variant differs from MINPACK in three places, all kept: the Jacobian's step is a
//! fixed `1e-5` (not `√ε·|x|`) and its evaluation is not counted in `nfev`; the initial step
//! bound falls back to `factor` when `|factor·‖Dx‖| ≤ 1e-4` (not only when it is zero); the
//! machine precision is `1.2e-16`.

/// How the forward-difference step of the Jacobian is taken.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(
    not(test),
    expect(
        dead_code,
        reason = "MINPACK's own step is the one scipy checks the port against"
    )
)]
pub(crate) enum Step {
    /// MINPACK's `fdjac2`: `h = √max(epsfcn, ε)·|x|`, or `√max(epsfcn, ε)` at `x = 0`.
    Relative {
        /// `epsfcn`.
        epsfcn: f64,
    },
    /// OpenSim's `fdjac2`: a constant `h`.
    Fixed(f64),
}

/// The settings of one `lmdif` run.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Settings {
    /// `ftol`: relative reduction of the sum of squares.
    pub ftol: f64,
    /// `xtol`: relative change of the scaled `x`.
    pub xtol: f64,
    /// `gtol`: the scaled gradient's cosine.
    pub gtol: f64,
    /// `maxfev`: function evaluations.
    pub maxfev: usize,
    /// `factor`: the initial step bound's factor.
    pub factor: f64,
    /// The Jacobian's step.
    pub step: Step,
    /// Whether the Jacobian's evaluation counts in `nfev` (MINPACK: yes; OpenSim: no).
    pub count_jacobian: bool,
    /// The initial step bound is `factor` when `|factor·‖Dx‖|` is at most this (MINPACK: 0,
    /// i.e. only when zero; OpenSim: 1e-4).
    pub delta_floor: f64,
    /// The machine precision of the stringent tests (MINPACK's `dpmpar(1)`: `f64::EPSILON`;
    /// OpenSim's `MACHEP`: 1.2e-16).
    pub epsmch: f64,
}

/// `dpmpar(2)`/`DWARF`: the smallest magnitude `lmpar` uses.
const DWARF: f64 = 1.0e-38;

impl Settings {
    /// What `WrapTorus::findClosestPoint` passes (ftol = xtol = 1e-4, gtol 0, maxfev 500,
    /// factor 0.2, mode 1) with OpenSim's `Lmdif.cpp`.
    pub(crate) const OPENSIM_TORUS: Settings = Settings {
        ftol: 1e-4,
        xtol: 1e-4,
        gtol: 0.0,
        maxfev: 500,
        factor: 0.2,
        step: Step::Fixed(1e-5),
        count_jacobian: false,
        delta_floor: 1e-4,
        epsmch: 1.2e-16,
    };
}

/// How a run ended: MINPACK's `info` (1–8) and the evaluations counted.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Outcome {
    /// The solution.
    pub x: f64,
    /// `info`: 1 ftol, 2 xtol, 3 both, 4 gtol, 5 maxfev, 6–8 machine precision.
    pub info: u8,
    /// `nfev`.
    pub nfev: usize,
}

/// `lmpar` for n = 1: the Levenberg–Marquardt parameter `par` (updated in place) and the
/// step `x` solving `min ‖(r; √par·d)·x − (qtb; 0)‖` with `‖d·x‖` within 10 % of `delta`
/// (or `par = 0` when the Gauss–Newton step is already inside the bound).
fn lmpar(r: f64, d: f64, qtb: f64, delta: f64, par: &mut f64) -> f64 {
    // The Gauss–Newton direction.
    let singular = r == 0.0;
    let mut x = if singular { 0.0 } else { qtb / r };
    let mut dxnorm = (d * x).abs();
    let mut fp = dxnorm - delta;
    if fp <= 0.1 * delta {
        *par = 0.0;
        return x;
    }
    let mut parl = 0.0;
    if !singular {
        let w = d * ((d * x) / dxnorm) / r;
        let temp = w.abs();
        parl = ((fp / delta) / temp) / temp;
    }
    let gnorm = ((r * qtb) / d).abs();
    let mut paru = gnorm / delta;
    if paru == 0.0 {
        paru = DWARF / delta.min(0.1);
    }
    *par = par.max(parl).min(paru);
    if *par == 0.0 {
        *par = gnorm / dxnorm;
    }
    let mut iter = 0;
    loop {
        iter += 1;
        if *par == 0.0 {
            *par = DWARF.max(0.001 * paru);
        }
        let (xs, sdiag) = qrsolv(r, par.sqrt() * d, qtb);
        x = xs;
        dxnorm = (d * x).abs();
        let previous = fp;
        fp = dxnorm - delta;
        if fp.abs() <= 0.1 * delta
            || (parl == 0.0 && fp <= previous && previous < 0.0)
            || iter == 10
        {
            return x;
        }
        let w = d * ((d * x) / dxnorm) / sdiag;
        let temp = w.abs();
        let parc = ((fp / delta) / temp) / temp;
        if fp > 0.0 {
            parl = parl.max(*par);
        }
        if fp < 0.0 {
            paru = paru.min(*par);
        }
        *par = parl.max(*par + parc);
    }
}

/// `qrsolv` for n = 1: the least-squares solution of `r·x = qtb`, `d·x = 0` by one Givens
/// rotation, and the rotated diagonal `s`.
fn qrsolv(r: f64, d: f64, qtb: f64) -> (f64, f64) {
    let (mut rr, mut wa) = (r, qtb);
    if d != 0.0 {
        let (sin, cos) = if r.abs() < d.abs() {
            let cotan = r / d;
            let sin = 0.5 / (0.25 + 0.25 * cotan * cotan).sqrt();
            (sin, sin * cotan)
        } else {
            let tan = d / r;
            let cos = 0.5 / (0.25 + 0.25 * tan * tan).sqrt();
            (cos * tan, cos)
        };
        rr = cos * rr + sin * d;
        wa *= cos;
    }
    let sdiag = rr;
    let x = if sdiag == 0.0 { 0.0 } else { wa / sdiag };
    (x, sdiag)
}

/// Minimises `f(x)²` from `x0` as MINPACK's `lmdif` (mode 1, m = n = 1) does with `settings`.
/// `f` is called exactly where `lmdif` calls it, in the same order.
pub(crate) fn lmdif1(mut f: impl FnMut(f64) -> f64, x0: f64, settings: &Settings) -> Outcome {
    let Settings {
        ftol,
        xtol,
        gtol,
        maxfev,
        factor,
        step,
        count_jacobian,
        delta_floor,
        epsmch,
    } = *settings;
    let mut x = x0;
    let mut fvec = f(x);
    let mut nfev = 1;
    let mut fnorm = fvec.abs();
    let mut par = 0.0;
    let mut iter = 1;
    let (mut diag, mut delta, mut xnorm) = (0.0, 0.0, 0.0);
    let done = |info: u8, x: f64, nfev: usize| Outcome { x, info, nfev };
    loop {
        // fdjac2.
        let h = match step {
            Step::Relative { epsfcn } => {
                let eps = epsfcn.max(epsmch).sqrt();
                let h = eps * x.abs();
                if h == 0.0 { eps } else { h }
            }
            Step::Fixed(h) => h,
        };
        let jac = (f(x + h) - fvec) / h;
        if count_jacobian {
            nfev += 1;
        }
        // qrfac of the 1×1 Jacobian: R = −J, column norm |J|; Qᵀf = −f.
        let acnorm = jac.abs();
        let r = -jac;
        let qtf = if jac != 0.0 { -fvec } else { fvec };
        if iter == 1 {
            diag = if acnorm == 0.0 { 1.0 } else { acnorm };
            xnorm = (diag * x).abs();
            delta = factor * xnorm;
            if delta.abs() <= delta_floor {
                delta = factor;
            }
        }
        let mut gnorm: f64 = 0.0;
        if fnorm != 0.0 && acnorm != 0.0 {
            gnorm = gnorm.max((r * (qtf / fnorm) / acnorm).abs());
        }
        if gnorm <= gtol {
            return done(4, x, nfev);
        }
        diag = diag.max(acnorm);
        loop {
            let p = -lmpar(r, diag, qtf, delta, &mut par);
            let trial = x + p;
            let pnorm = (diag * p).abs();
            if iter == 1 {
                delta = delta.min(pnorm);
            }
            let ftrial = f(trial);
            nfev += 1;
            let fnorm1 = ftrial.abs();
            let mut actred = -1.0;
            if 0.1 * fnorm1 < fnorm {
                let temp = fnorm1 / fnorm;
                actred = 1.0 - temp * temp;
            }
            let temp1 = (r * p).abs() / fnorm;
            let temp2 = (par.sqrt() * pnorm) / fnorm;
            let prered = temp1 * temp1 + (temp2 * temp2) / 0.5;
            let dirder = -(temp1 * temp1 + temp2 * temp2);
            let ratio = if prered != 0.0 { actred / prered } else { 0.0 };
            if ratio <= 0.25 {
                let mut temp = if actred >= 0.0 {
                    0.5
                } else {
                    0.5 * dirder / (dirder + 0.5 * actred)
                };
                if 0.1 * fnorm1 >= fnorm || temp < 0.1 {
                    temp = 0.1;
                }
                delta = temp * delta.min(pnorm / 0.1);
                par /= temp;
            } else if par == 0.0 || ratio >= 0.75 {
                delta = pnorm / 0.5;
                par *= 0.5;
            }
            if ratio >= 1e-4 {
                x = trial;
                xnorm = (diag * x).abs();
                fvec = ftrial;
                fnorm = fnorm1;
                iter += 1;
            }
            let reduced = actred.abs() <= ftol && prered <= ftol && 0.5 * ratio <= 1.0;
            let small_step = delta <= xtol * xnorm;
            match (reduced, small_step) {
                (true, true) => return done(3, x, nfev),
                (false, true) => return done(2, x, nfev),
                (true, false) => return done(1, x, nfev),
                (false, false) => {}
            }
            let mut info = 0;
            if nfev >= maxfev {
                info = 5;
            }
            if actred.abs() <= epsmch && prered <= epsmch && 0.5 * ratio <= 1.0 {
                info = 6;
            }
            if delta <= epsmch * xnorm {
                info = 7;
            }
            if gnorm <= epsmch {
                info = 8;
            }
            if info != 0 {
                return done(info, x, nfev);
            }
            if ratio >= 1e-4 {
                break;
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// MINPACK's own settings as scipy's `leastsq` passes them (`epsfcn` = ε).
    fn minpack(ftol: f64, xtol: f64, maxfev: usize, factor: f64) -> Settings {
        Settings {
            ftol,
            xtol,
            gtol: 0.0,
            maxfev,
            factor,
            step: Step::Relative {
                epsfcn: f64::EPSILON,
            },
            count_jacobian: true,
            delta_floor: 0.0,
            epsmch: f64::EPSILON,
        }
    }

    /// The torus residual of `scripts/lmdif1_scipy_reference.py`.
    fn circle(u: f64) -> f64 {
        let p1 = Vec3::new(0.09, -0.02, 0.04);
        let p2 = Vec3::new(-0.03, 0.07, -0.05);
        super::super::torus::circle_residual(&p1, &p2, 0.05, u)
    }

    use crate::spatial::Vec3;

    fn problem(name: &str) -> fn(f64) -> f64 {
        match name {
            "cubic" => |x| x * x * x - 2.0,
            "exp" => |x: f64| x.exp() - 3.0,
            "atan" => |x: f64| x.atan(),
            "no_root" => |x| x * x + 1.0,
            "circle" => circle,
            other => panic!("unknown problem {other}"),
        }
    }

    #[test]
    fn every_evaluation_is_where_scipys_minpack_lmdif_makes_it() {
        let path = concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/../../fixtures/osim/wrap/lmdif1_scipy.txt"
        );
        let text = std::fs::read_to_string(path).expect("the scipy fixture");
        let mut runs = 0;
        for line in text.lines().filter(|l| !l.starts_with('#')) {
            let fields: Vec<&str> = line.split(';').collect();
            let [name, settings, x0, info, nfev, x, calls] = fields[..] else {
                panic!("bad line {line}");
            };
            let settings = match settings {
                "torus" => minpack(1e-4, 1e-4, 500, 0.2),
                "scipy_default" => minpack(1.49012e-08, 1.49012e-08, 400, 100.0),
                other => panic!("unknown settings {other}"),
            };
            let f = problem(name);
            let expected: Vec<f64> = calls.split(' ').map(|c| c.parse().unwrap()).collect();
            let mut seen = Vec::new();
            let outcome = lmdif1(
                |u| {
                    seen.push(u);
                    f(u)
                },
                x0.parse().unwrap(),
                &settings,
            );
            assert_eq!(seen.len(), expected.len(), "{line}: {seen:?}");
            for (a, b) in seen.iter().zip(&expected) {
                assert!(
                    (a - b).abs() <= 1e-14 * b.abs().max(1e-300),
                    "{line}: {seen:?}"
                );
            }
            assert_eq!(outcome.info, info.parse::<u8>().unwrap(), "{line}");
            assert_eq!(outcome.nfev, nfev.parse::<usize>().unwrap(), "{line}");
            let x: f64 = x.parse().unwrap();
            assert!((outcome.x - x).abs() <= 1e-14 * x.abs(), "{line}");
            runs += 1;
        }
        assert_eq!(runs, 11);
    }

    #[test]
    fn opensims_variant_steps_by_1e_5_and_counts_no_jacobian() {
        // x³ − 2 from 1: OpenSim's Jacobian is probed at x + 1e-5, and nfev counts only the
        // initial and trial evaluations.
        let mut seen = Vec::new();
        let outcome = lmdif1(
            |x| {
                seen.push(x);
                x * x * x - 2.0
            },
            1.0,
            &Settings::OPENSIM_TORUS,
        );
        assert_eq!(seen[1], 1.0 + 1e-5);
        assert_eq!(outcome.nfev, 1 + seen.len() / 2);
        assert!((outcome.x - 2f64.cbrt()).abs() < 1e-3);
        // The step bound from 0 is `factor`: the first trial is 0.2 away (in units of the
        // scale, the slope 1 + O(1e-5)).
        let mut first = Vec::new();
        lmdif1(
            |x| {
                first.push(x);
                x.exp() - 3.0
            },
            0.0,
            &Settings::OPENSIM_TORUS,
        );
        assert!((first[2] - 0.2).abs() < 1e-4);
    }
}
