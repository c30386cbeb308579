//! Small text helpers shared by the readers: fields with their positions, number parsing with
//! located errors, and number formatting that round-trips.

use std::path::Path;

use crate::error::IoError;

/// A field of a line: its 1-based character column and its text.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) struct Field<'a> {
    pub column: usize,
    pub text: &'a str,
}

/// Splits a line on runs of whitespace (tabs or spaces), keeping each field's position.
pub(crate) fn whitespace_fields(line: &str) -> Vec<Field<'_>> {
    let mut fields = Vec::new();
    let mut start = None;
    let mut column = 0;
    for (chars, (byte, ch)) in line.char_indices().enumerate() {
        if ch.is_whitespace() {
            if let Some(s) = start.take() {
                fields.push(Field {
                    column,
                    text: &line[s..byte],
                });
            }
        } else if start.is_none() {
            start = Some(byte);
            column = chars + 1;
        }
    }
    if let Some(s) = start {
        fields.push(Field {
            column,
            text: &line[s..],
        });
    }
    fields
}

/// Builds a parse error.
pub(crate) fn parse_error(path: &Path, line: usize, column: usize, message: String) -> IoError {
    IoError::Parse {
        path: path.to_path_buf(),
        line,
        column,
        message,
    }
}

/// Parses a finite number, or explains why the field is not one.
pub(crate) fn parse_number(
    path: &Path,
    line: usize,
    field: Field<'_>,
    label: &str,
) -> Result<f64, IoError> {
    match field.text.parse::<f64>() {
        Ok(v) if v.is_finite() => Ok(v),
        Ok(v) => Err(parse_error(
            path,
            line,
            field.column,
            format!(
                "non-finite value '{}' ({v}) in column '{label}'",
                field.text
            ),
        )),
        Err(_) => Err(parse_error(
            path,
            line,
            field.column,
            format!("'{}' in column '{label}' is not a number", field.text),
        )),
    }
}

/// Formats a number so that parsing it gives back exactly the same `f64`: the shortest such
/// text, in plain notation for ordinary magnitudes and in exponent notation otherwise.
pub fn format_number(value: f64) -> String {
    let magnitude = value.abs();
    if value == 0.0 {
        "0".to_string()
    } else if (1e-5..1e15).contains(&magnitude) {
        format!("{value}")
    } else {
        format!("{value:e}")
    }
}

/// Formats a number with `digits` significant digits (as C's `%.*g`).
pub fn format_significant(value: f64, digits: usize) -> String {
    let digits = digits.max(1);
    if value == 0.0 {
        return "0".to_string();
    }
    // The exponent after rounding to `digits` digits decides the notation, as in C.
    let scientific = format!("{:.*e}", digits - 1, value);
    let Some((mantissa, exp)) = scientific.split_once('e') else {
        return scientific;
    };
    let exponent: i32 = exp.parse().unwrap_or(0);
    if exponent < -4 || exponent >= digits as i32 {
        format!("{}e{}", trim_zeros(mantissa), exponent)
    } else {
        let decimals = (digits as i32 - 1 - exponent).max(0) as usize;
        trim_zeros(&format!("{value:.decimals$}")).to_string()
    }
}

fn trim_zeros(s: &str) -> &str {
    if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.')
    } else {
        s
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fields_keep_positions() {
        let f = whitespace_fields("  time\t a  b\t");
        assert_eq!(
            f,
            vec![
                Field {
                    column: 3,
                    text: "time"
                },
                Field {
                    column: 9,
                    text: "a"
                },
                Field {
                    column: 12,
                    text: "b"
                }
            ]
        );
    }

    #[test]
    fn numbers_round_trip() {
        for v in [
            0.1,
            -1.0 / 3.0,
            1e-7,
            6.02e23,
            -0.0,
            12345.678,
            f64::MIN_POSITIVE,
        ] {
            assert_eq!(format_number(v).parse::<f64>().unwrap(), v);
        }
        assert_eq!(format_number(1e-7), "1e-7");
        assert_eq!(format_number(0.25), "0.25");
    }

    #[test]
    fn significant_digits_like_printf_g() {
        assert_eq!(format_significant(8.049884, 6), "8.04988");
        assert_eq!(format_significant(-2.5573, 6), "-2.5573");
        assert_eq!(format_significant(0.000012345678, 6), "1.23457e-5");
        assert_eq!(format_significant(1234567.0, 6), "1.23457e6");
        assert_eq!(format_significant(100.0, 6), "100");
        assert_eq!(format_significant(9.9999999, 6), "10");
        assert_eq!(format_significant(0.0001, 6), "0.0001");
    }
}
