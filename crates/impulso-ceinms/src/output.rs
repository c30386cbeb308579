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

/// The files CEINMS writes for an open-loop offline run, in the order it logs them. Note
/// CEINMS's spelling of `FiberLenghts`.
pub const OUTPUT_FILES: [&str; 8] = [
    "Activations",
    "FiberLenghts",
    "NormFiberLengths",
    "FiberVelocities",
    "NormFiberVelocities",
    "PennationAngles",
    "MuscleForces",
    "Torques",
];

/// A number as C++'s default `std::ostream << double` writes it (`%g`, 6 significant
/// digits, at least two exponent digits, the sign of negative zero kept).
pub fn format_cpp_double(value: f64) -> String {
    if value == 0.0 {
        return if value.is_sign_negative() { "-0" } else { "0" }.to_string();
    }
    if !value.is_finite() {
        return if value.is_nan() {
            "nan".to_string()
        } else if value > 0.0 {
            "inf".to_string()
        } else {
            "-inf".to_string()
        };
    }
    let text = impulso_io::format_significant(value, 6);
    match text.split_once('e') {
        Some((mantissa, exponent)) => {
            let (sign, digits) = match exponent.strip_prefix('-') {
                Some(d) => ('-', d),
                None => ('+', exponent.trim_start_matches('+')),
            };
            format!("{mantissa}e{sign}{digits:0>2}")
        }
        None => text,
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
    for (i, t) in series.time().iter().enumerate() {
        out.push_str(&format_cpp_double(*t));
        out.push('\t');
        for column in series.columns() {
            out.push_str(&format_cpp_double(column[i]));
            out.push('\t');
        }
        out.push('\n');
    }
    out
}

/// Writes `series` as CEINMS would to `dir/<name>.sto`, atomically.
pub fn write_ceinms_output(dir: &Path, name: &str, series: &TimeSeries) -> Result<()> {
    let path = dir.join(format!("{name}.sto"));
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
        ] {
            assert_eq!(format_cpp_double(v), text, "{v}");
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
