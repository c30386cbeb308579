//! CEINMS's output files (`QueuesToStorageFiles`): what they are called, and their text.
//!
//! ```text
//! CEINMS output
//! datacolumns 35
//! datarows 1000
//! endheader
//! time<TAB>add_brev_r<TAB>…<TAB>psoas_r<TAB>
//! 0.01<TAB>-0<TAB>…<TAB>
//! ```
//!
//! Every field, the last included, is followed by a tab; numbers are written as C++'s
//! `operator<<` writes a `double` by default (`%g` with 6 significant digits: `-0`, `1e-05`).
//! `impulso_io::read_storage` reads these files.

use std::path::Path;

use impulso_core::TimeSeries;

use crate::error::Result;

/// A file CEINMS writes after a run (`QueuesToStorageFiles`), named as CEINMS names it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum CeinmsOutput {
    /// `Activations.sto`: every MTU's activation.
    Activations,
    /// `FiberLenghts.sto` (CEINMS's spelling): every MTU's fibre length, m.
    FiberLengths,
    /// `NormFiberLengths.sto`: fibre length / optimal fibre length.
    NormFiberLengths,
    /// `FiberVelocities.sto`: fibre velocity, m/s.
    FiberVelocities,
    /// `NormFiberVelocities.sto`: fibre velocity / (l_opt v_max), clipped to ±1.
    NormFiberVelocities,
    /// `PennationAngles.sto`: pennation angle, rad.
    PennationAngles,
    /// `MuscleForces.sto`: MTU force, N.
    MuscleForces,
    /// `Torques.sto`: every DOF's joint moment, N·m.
    Torques,
    /// `AdjustedEmgs.sto` (hybrid runs only): every MTU's excitation.
    AdjustedEmgs,
}

impl CeinmsOutput {
    /// The files CEINMS writes for an open-loop run, in the order it logs them.
    pub const OPEN_LOOP: [CeinmsOutput; 8] = [
        CeinmsOutput::Activations,
        CeinmsOutput::FiberLengths,
        CeinmsOutput::NormFiberLengths,
        CeinmsOutput::FiberVelocities,
        CeinmsOutput::NormFiberVelocities,
        CeinmsOutput::PennationAngles,
        CeinmsOutput::MuscleForces,
        CeinmsOutput::Torques,
    ];

    /// The file's name without `.sto`, spelt as CEINMS spells it (`FiberLenghts`).
    pub const fn file_stem(self) -> &'static str {
        match self {
            CeinmsOutput::Activations => "Activations",
            CeinmsOutput::FiberLengths => "FiberLenghts",
            CeinmsOutput::NormFiberLengths => "NormFiberLengths",
            CeinmsOutput::FiberVelocities => "FiberVelocities",
            CeinmsOutput::NormFiberVelocities => "NormFiberVelocities",
            CeinmsOutput::PennationAngles => "PennationAngles",
            CeinmsOutput::MuscleForces => "MuscleForces",
            CeinmsOutput::Torques => "Torques",
            CeinmsOutput::AdjustedEmgs => "AdjustedEmgs",
        }
    }
}

impl std::fmt::Display for CeinmsOutput {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.file_stem())
    }
}

/// A number as C++'s default `std::ostream << double` writes it (`%g`, 6 significant
/// digits, at least two exponent digits, the sign of negative zero kept).
pub fn format_cpp_double(value: f64) -> String {
    let mut out = String::new();
    push_cpp_double(&mut out, value, &mut String::new());
    out
}

/// Appends `value` as [`format_cpp_double`] writes it; `scratch` is working memory.
fn push_cpp_double(out: &mut String, value: f64, scratch: &mut String) {
    use std::fmt::Write as _;
    if value == 0.0 {
        out.push_str(if value.is_sign_negative() { "-0" } else { "0" });
        return;
    }
    if !value.is_finite() {
        out.push_str(if value.is_nan() {
            "nan"
        } else if value > 0.0 {
            "inf"
        } else {
            "-inf"
        });
        return;
    }
    // Correctly rounded to 6 significant digits: "d.ddddde±x".
    scratch.clear();
    let _ = write!(scratch, "{:.5e}", value.abs());
    let (mantissa, exponent) = scratch.split_once('e').unwrap_or((scratch.as_str(), "0"));
    let exponent: i32 = exponent.parse().unwrap_or(0);
    let digits: Vec<u8> = mantissa.bytes().filter(u8::is_ascii_digit).collect();
    // Significant digits without trailing zeros (at least one).
    let used = digits.iter().rposition(|&d| d != b'0').map_or(1, |i| i + 1);
    if value < 0.0 {
        out.push('-');
    }
    if !(-4..6).contains(&exponent) {
        out.push(char::from(digits[0]));
        if used > 1 {
            out.push('.');
            digits[1..used]
                .iter()
                .for_each(|&d| out.push(char::from(d)));
        }
        let _ = write!(
            out,
            "e{}{:02}",
            if exponent < 0 { '-' } else { '+' },
            exponent.abs()
        );
    } else if exponent < 0 {
        out.push_str("0.");
        (1..-exponent).for_each(|_| out.push('0'));
        digits[..used].iter().for_each(|&d| out.push(char::from(d)));
    } else {
        let whole = exponent as usize + 1;
        for i in 0..whole {
            out.push(char::from(*digits.get(i).unwrap_or(&b'0')));
        }
        if used > whole {
            out.push('.');
            digits[whole..used]
                .iter()
                .for_each(|&d| out.push(char::from(d)));
        }
    }
}

/// The text of a CEINMS output file: `series` with its time column, in CEINMS's layout.
pub fn format_ceinms_output(series: &TimeSeries) -> String {
    let mut out = String::with_capacity(16 * (series.n_columns() + 1) * (series.len() + 1));
    out.push_str("CEINMS output\n");
    out.push_str(&format!("datacolumns {}\n", series.n_columns() + 1));
    out.push_str(&format!("datarows {}\n", series.len()));
    out.push_str("endheader\ntime\t");
    for name in series.names() {
        out.push_str(name);
        out.push('\t');
    }
    out.push('\n');
    let mut scratch = String::new();
    for (i, t) in series.time().iter().enumerate() {
        push_cpp_double(&mut out, *t, &mut scratch);
        out.push('\t');
        for column in series.columns() {
            push_cpp_double(&mut out, column[i], &mut scratch);
            out.push('\t');
        }
        out.push('\n');
    }
    out
}

/// Writes `series` as CEINMS would to `dir/<file>.sto`, atomically.
pub fn write_ceinms_output(dir: &Path, file: CeinmsOutput, series: &TimeSeries) -> Result<()> {
    let path = dir.join(format!("{}.sto", file.file_stem()));
    impulso_io::atomic_write(&path, format_ceinms_output(series).as_bytes())?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_as_cpp_writes_them() {
        for (v, text) in [
            (0.0, "0"),
            (-0.0, "-0"),
            (0.01, "0.01"),
            (8.049884, "8.04988"),
            (8.68059e-05, "8.68059e-05"),
            (-2.63967e-5, "-2.63967e-05"),
            (1234567.0, "1.23457e+06"),
            (1e100, "1e+100"),
            (100.0, "100"),
            (0.0001, "0.0001"),
            (123456.4, "123456"),
            (999999.7, "1e+06"),
            (-0.000123456789, "-0.000123457"),
            (0.00099999995, "0.001"),
            (12.5, "12.5"),
            (1e-5, "1e-05"),
        ] {
            assert_eq!(format_cpp_double(v), text, "{v}");
        }
    }

    /// The same numbers through `impulso_io::format_significant` (a different algorithm: two
    /// exact formattings), with C's exponent spelling.
    fn through_io(v: f64) -> String {
        let text = impulso_io::format_significant(v, 6);
        match text.split_once('e') {
            Some((m, e)) => {
                let (sign, d) = e.strip_prefix('-').map_or(('+', e), |d| ('-', d));
                format!("{m}e{sign}{d:0>2}")
            }
            None => text,
        }
    }

    proptest::proptest! {
        #[test]
        fn agrees_with_impulso_io(mantissa in -1.0f64..1.0, exponent in -12i32..12) {
            let v = mantissa * 10f64.powi(exponent);
            proptest::prop_assume!(v != 0.0);
            proptest::prop_assert_eq!(format_cpp_double(v), through_io(v));
            let back: f64 = format_cpp_double(v).parse().unwrap();
            proptest::prop_assert!((back - v).abs() <= 5.0000001e-6 * v.abs());
        }
    }

    #[test]
    fn layout() {
        let s = TimeSeries::new(
            vec![0.01, 0.02],
            vec!["a".into(), "b".into()],
            vec![vec![1.0, -0.0], vec![0.5, 2.0]],
        )
        .unwrap();
        assert_eq!(
            format_ceinms_output(&s),
            "CEINMS output\ndatacolumns 3\ndatarows 2\nendheader\ntime\ta\tb\t\n\
             0.01\t1\t0.5\t\n0.02\t-0\t2\t\n"
        );
    }
}
