//! CEINMS-RT B-spline coefficient files (`SplineCoeff/<subject>_Coefficients_<k>.bin`).
//!
//! Despite the extension they are text (SPEC §8), one file per group of muscles that span the
//! same DOFs, as CEINMS-RT's `MTUSplineDataWrite` writes them and `MTUSplineDataRead` reads
//! them:
//!
//! ```text
//! Name of the subject<TAB>Number of DOFNumbers of Muscle      (a header line)
//! LowerLimbModel<TAB>2<TAB>2                                  (subject, DOFs, muscles)
//!
//! ankle_angle_r -1.570796 1.570796 9                          (per DOF: name lower upper n)
//! knee_angle_r -2.094395 0.174533 9
//!
//! med_gas_r<TAB>lat_gas_r<TAB>                                (the muscles, in line order)
//! Muscle number<TAB>Coefficients<TAB>…                        (a header line)
//! 0<TAB>c_0<TAB>c_1 …                                         (per muscle: index, coefficients)
//! ```
//!
//! Only the first `Π(n_i + 3)` numbers after the index are the spline's coefficients (axis 0,
//! the first DOF line, fastest); the rest of the line holds CEINMS-RT's intermediate
//! "phase" coefficients, which it reads and never uses to evaluate. Muscle line `i` belongs
//! to the `i`-th name of the names line: checked against OpenSim's generic gait2392 lengths
//! (the tests), which a permuted assignment misses by centimetres.

use crate::axis::Axis;
use crate::error::{KinematicsError, Result};
use crate::set::NamedSpline;
use crate::tensor::{TensorSpline, context, n_coefficients};

/// One parsed coefficient file.
#[derive(Debug, Clone, PartialEq)]
pub struct CeinmsRtCoefficients {
    /// The subject name of the second line.
    pub subject: String,
    /// The DOFs with their axes, in file (axis) order.
    pub dofs: Vec<(String, Axis)>,
    /// One spline per muscle, in file order.
    pub splines: Vec<NamedSpline>,
}

struct Lines<'a> {
    file: &'a str,
    lines: std::iter::Peekable<std::iter::Enumerate<std::str::Lines<'a>>>,
}

impl<'a> Lines<'a> {
    /// The next non-blank line and its 1-based number.
    fn next(&mut self, what: &str) -> Result<(usize, &'a str)> {
        for (i, line) in self.lines.by_ref() {
            if !line.trim().is_empty() {
                return Ok((i + 1, line));
            }
        }
        Err(KinematicsError::Parse {
            file: self.file.into(),
            line: 0,
            column: 0,
            message: format!("the file ends before {what}"),
        })
    }
}

/// Whitespace-separated fields of `line` with their 1-based columns.
fn fields(line: &str) -> impl Iterator<Item = (usize, &str)> {
    let mut fields = Vec::new();
    let mut start = None;
    for (i, ch) in line.char_indices() {
        match (ch.is_whitespace(), start) {
            (false, None) => start = Some(i),
            (true, Some(s)) => {
                fields.push((s + 1, &line[s..i]));
                start = None;
            }
            _ => {}
        }
    }
    if let Some(s) = start {
        fields.push((s + 1, &line[s..]));
    }
    fields.into_iter()
}

/// Parses the text of one coefficient file; `file` names it in error messages.
pub fn parse_ceinms_rt(text: &str, file: &str) -> Result<CeinmsRtCoefficients> {
    let mut lines = Lines {
        file,
        lines: text.lines().enumerate().peekable(),
    };
    let error = |line: usize, column: usize, message: String| KinematicsError::Parse {
        file: file.into(),
        line,
        column,
        message,
    };
    let number = |line: usize, (column, text): (usize, &str), what: &str| -> Result<f64> {
        text.parse::<f64>()
            .ok()
            .filter(|v| v.is_finite())
            .ok_or_else(|| {
                error(
                    line,
                    column,
                    format!("{what} '{text}' is not a finite number"),
                )
            })
    };
    let count = |line: usize, field: Option<(usize, &str)>, what: &str| -> Result<usize> {
        let (column, text) = field.ok_or_else(|| error(line, 0, format!("missing {what}")))?;
        text.parse::<usize>()
            .map_err(|_| error(line, column, format!("{what} '{text}' is not a count")))
    };

    lines.next("the header line")?;
    let (n, line) = lines.next("the subject line")?;
    let mut f = fields(line);
    let subject = f.next().map(|(_, s)| s.to_string()).unwrap_or_default();
    let n_dofs = count(n, f.next(), "number of DOFs")?;
    let n_muscles = count(n, f.next(), "number of muscles")?;
    if !(1..=crate::tensor::MAX_DIMS).contains(&n_dofs) {
        return Err(error(
            n,
            0,
            format!("{n_dofs} DOFs: this reader takes 1 to 4"),
        ));
    }

    let mut dofs = Vec::with_capacity(n_dofs);
    for _ in 0..n_dofs {
        let (n, line) = lines.next("a DOF line")?;
        let f: Vec<(usize, &str)> = fields(line).collect();
        if f.len() < 4 {
            return Err(error(
                n,
                1,
                "a DOF line needs: name lower upper intervals".into(),
            ));
        }
        let lower = number(n, f[1], "lower bound")?;
        let upper = number(n, f[2], "upper bound")?;
        let intervals = count(n, Some(f[3]), "number of intervals")?;
        let axis = Axis::new(lower, upper, intervals).map_err(|e| {
            error(
                n,
                f[1].0,
                context(e, &format!("DOF '{}'", f[0].1)).to_string(),
            )
        })?;
        dofs.push((f[0].1.to_string(), axis));
    }

    let (n, line) = lines.next("the muscle names")?;
    let names: Vec<&str> = fields(line).map(|(_, s)| s).collect();
    if names.len() != n_muscles {
        return Err(error(
            n,
            1,
            format!(
                "{} muscle names, the subject line says {n_muscles}",
                names.len()
            ),
        ));
    }
    lines.next("the coefficient header line")?;

    let axes: Vec<Axis> = dofs.iter().map(|(_, a)| *a).collect();
    let needed = n_coefficients(&axes);
    let mut splines = Vec::with_capacity(n_muscles);
    for (i, name) in names.iter().enumerate() {
        let (n, line) = lines.next(&format!("the coefficients of '{name}'"))?;
        let mut f = fields(line);
        let index = count(n, f.next(), "muscle number")?;
        if index != i {
            return Err(error(
                n,
                1,
                format!("muscle number {index}, expected {i} ('{name}')"),
            ));
        }
        let coefficients = f
            .take(needed)
            .map(|field| number(n, field, "coefficient"))
            .collect::<Result<Vec<f64>>>()?;
        if coefficients.len() < needed {
            return Err(error(
                n,
                line.len(),
                format!(
                    "'{name}' has {} coefficients, its DOFs need {needed}",
                    coefficients.len()
                ),
            ));
        }
        splines.push(NamedSpline {
            mtu: name.to_string(),
            dofs: dofs.iter().map(|(d, _)| d.clone()).collect(),
            spline: TensorSpline::new(axes.clone(), coefficients)?.into(),
        });
    }
    Ok(CeinmsRtCoefficients {
        subject,
        dofs,
        splines,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    const ONE: &str = "Name of the subject\tNumber of DOFNumbers of Muscle\nS\t1\t1\n\n\
                       knee_angle_r -2.0 0.0 2\n\nvas_lat_r\t\n\
                       Muscle number\tCoefficients\n0\t0.1\t0.2\t0.3\t0.4\t0.5\t9\t9\n";

    #[test]
    fn parses_and_takes_only_the_spline_coefficients() {
        let c = parse_ceinms_rt(ONE, "x.bin").unwrap();
        assert_eq!(c.subject, "S");
        assert_eq!(c.dofs[0].0, "knee_angle_r");
        assert_eq!(
            c.splines[0].spline.pieces()[0].coefficients(),
            &[0.1, 0.2, 0.3, 0.4, 0.5]
        );
    }

    #[test]
    fn errors_are_located() {
        let bad = ONE.replace("0.3", "x3");
        let e = parse_ceinms_rt(&bad, "x.bin").unwrap_err().to_string();
        assert!(e.starts_with("x.bin:8:11:"), "{e}");
        let short = ONE.replace("\t0.5\t9\t9", "");
        let e = parse_ceinms_rt(&short, "x.bin").unwrap_err().to_string();
        assert!(e.contains("need 5"), "{e}");
        let e = parse_ceinms_rt(&ONE.replace("S\t1\t1", "S\t1\t2"), "x.bin")
            .unwrap_err()
            .to_string();
        assert!(e.contains("x.bin:6:1:"), "{e}");
        let e = parse_ceinms_rt(&ONE.replace("-2.0 0.0", "0.0 -2.0"), "x.bin")
            .unwrap_err()
            .to_string();
        assert!(e.contains("x.bin:4:") && e.contains("knee_angle_r"), "{e}");
    }
}
