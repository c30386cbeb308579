//! # impulso-io
//!
//! Reads and writes the files biomechanists already have, with no OpenSim install:
//!
//! * [`storage`]: OpenSim `.sto` / `.mot` (version-1 and the legacy `datacolumns` header that
//!   CEINMS reads and writes), exact round trip, degree → radian conversion from the header;
//! * [`csv`]: plain CSV tables and time series;
//! * [`trial`]: a trial folder (angles, moments, EMG, ground reactions) loaded into an
//!   [`impulso_core::Trial`] with its stances;
//! * [`input`]: input files read defensively (regular files only, a size limit, no BOM);
//! * [`output`]: outputs checked before the work, [`atomic_write`] (files written whole or
//!   not at all), multi-file outputs written as a whole ([`output::StagedFolder`]) and
//!   per-output locks ([`output::OutputLock`]);
//! * `c3d` (cargo feature `c3d`): the analog channels of a C3D file (raw EMG) as a
//!   [`impulso_core::TimeSeries`].
//!
//! Every error names the file, and a parse error the line and the column where the problem is:
//!
//! ```
//! use impulso_io::storage::parse_storage;
//! let err = parse_storage("ik\nendheader\ntime\tknee_angle_r\n0\t-5\n0.01\toops\n", "ik.mot".as_ref())
//!     .unwrap_err();
//! assert_eq!(err.to_string(), "ik.mot:5:6: 'oops' in column 'knee_angle_r' is not a number");
//! ```

#![deny(missing_docs)]

#[cfg(feature = "c3d")]
pub mod c3d;
pub mod csv;
pub mod error;
pub mod input;
#[cfg(feature = "mutation")]
pub mod mutation;
pub mod output;
pub mod storage;
mod text;
pub mod trial;

use std::path::Path;

pub use error::{IoError, Result};
pub use input::{read_bytes, read_text};
pub use output::atomic_write;
pub use storage::{Storage, read_storage, write_storage};
pub use text::{format_number, format_significant};
pub use trial::{TrialFiles, load_trial};

use impulso_core::TimeSeries;

/// Reads a time series from `.sto`, `.mot` (OpenSim storage) or `.csv` (first column time),
/// choosing by the extension. Degree columns stay in degrees and are marked so.
pub fn read_series(path: impl AsRef<Path>) -> Result<TimeSeries> {
    let path = path.as_ref();
    match path.extension().and_then(|e| e.to_str()) {
        Some(ext) if ext.eq_ignore_ascii_case("csv") => csv::read_csv_series(path),
        _ => Ok(read_storage(path)?.series),
    }
}
