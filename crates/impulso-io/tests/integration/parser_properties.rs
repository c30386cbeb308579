//! Property tests of the storage and CSV parsers: exact round trips, and no panic on any input
//! (a cheap, always-on fuzzer: random text, and random mutations of a valid file).

use std::path::Path;

use impulso_core::{TimeSeries, Unit};
use impulso_io::csv::{format_csv_series, parse_table};
use impulso_io::storage::{
    HeaderStyle, Precision, Storage, WriteOptions, format_storage, parse_storage,
};
use proptest::prelude::*;

fn finite() -> impl Strategy<Value = f64> {
    prop_oneof![
        -1e6f64..1e6,
        -1.0f64..1.0,
        (-300i32..300).prop_map(|e| 1.2345678901234567 * 10f64.powi(e)),
        Just(0.0),
    ]
}

fn series() -> impl Strategy<Value = TimeSeries> {
    (1usize..6, 1usize..40).prop_flat_map(|(n_columns, n_rows)| {
        (
            prop::collection::vec(0.001f64..1.0, n_rows),
            prop::collection::vec(prop::collection::vec(finite(), n_rows), n_columns),
            any::<bool>(),
        )
            .prop_map(move |(gaps, columns, degrees)| {
                let mut t = -0.5;
                let time = gaps
                    .iter()
                    .map(|g| {
                        t += g;
                        t
                    })
                    .collect();
                let names = (0..columns.len()).map(|i| format!("c{i}_angle")).collect();
                let s = TimeSeries::new(time, names, columns).unwrap();
                if degrees {
                    s.with_units(Unit::Degree)
                } else {
                    s
                }
            })
    })
}

proptest! {
    /// Written and read again, a storage file gives back exactly the same numbers and header.
    #[test]
    fn storage_round_trips_exactly(s in series(), legacy in any::<bool>()) {
        let mut storage = Storage::new("generated", s);
        if legacy {
            storage.header.style = HeaderStyle::Legacy;
            storage.header.version = None;
        }
        let text = format_storage(&storage, &WriteOptions::default());
        let back = parse_storage(&text, Path::new("p.sto")).unwrap();
        prop_assert_eq!(&back.series.time(), &storage.series.time());
        prop_assert_eq!(back.series.columns(), storage.series.columns());
        prop_assert_eq!(back.header.style, storage.header.style);
        prop_assert_eq!(back.in_degrees(), storage.in_degrees());
        // And a second round trip is byte-identical.
        prop_assert_eq!(format_storage(&back, &WriteOptions::default()), text);
    }

    /// Six significant digits (what CEINMS writes) stay within half a unit in the last place.
    #[test]
    fn significant_digits_are_close(s in series()) {
        let storage = Storage::new("g", s);
        let options = WriteOptions { precision: Precision::Significant(6) };
        if let Ok(back) = parse_storage(&format_storage(&storage, &options), Path::new("p.sto")) {
            for (a, b) in back.series.columns().iter().zip(storage.series.columns()) {
                for (x, y) in a.iter().zip(b) {
                    prop_assert!((x - y).abs() <= 5e-6 * y.abs());
                }
            }
        }
    }

    /// CSV series round-trip exactly too.
    #[test]
    fn csv_round_trips_exactly(s in series()) {
        let table = parse_table(&format_csv_series(&s), Path::new("p.csv")).unwrap();
        for (i, name) in s.names().iter().enumerate() {
            prop_assert_eq!(table.column(name).unwrap(), s.column_at(i).to_vec());
        }
    }

    /// Arbitrary text never panics the parsers.
    #[test]
    fn arbitrary_text_never_panics(text in "(?s).{0,400}") {
        let _ = parse_storage(&text, Path::new("fuzz.sto"));
        let _ = parse_table(&text, Path::new("fuzz.csv"));
    }

    /// Random edits of a valid file never panic; when they parse, every value is finite.
    #[test]
    fn mutated_files_never_panic(
        edits in prop::collection::vec((0usize..400, prop_oneof![
            Just("\t"), Just("\n"), Just(" "), Just("nan"), Just("-"), Just("e9"),
            Just("endheader"), Just("nRows=3"), Just("inDegrees=yes"), Just("x"), Just(""),
        ]), 1..8)
    ) {
        let mut text = String::from(
            "Coordinates\nversion=1\nnRows=3\nnColumns=3\ninDegrees=yes\nendheader\n\
             time\tknee_angle_r\tankle_angle_r\n0\t-10\t5\n0.01\t-11\t5.5\n0.02\t-12\t6\n",
        );
        for (at, insert) in edits {
            let mut at = at.min(text.len());
            while !text.is_char_boundary(at) {
                at -= 1;
            }
            text.insert_str(at, insert);
        }
        if let Ok(storage) = parse_storage(&text, Path::new("mutated.mot")) {
            for column in storage.series.columns() {
                prop_assert!(column.iter().all(|v| v.is_finite()));
            }
        }
    }
}
