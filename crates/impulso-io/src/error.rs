//! Errors of the file readers and writers: every one names the file, and a parse error also the
//! line and column (both 1-based, as editors count).

use std::path::PathBuf;

use thiserror::Error;

/// Result alias of `impulso-io`.
pub type Result<T, E = IoError> = std::result::Result<T, E>;

/// What can go wrong reading or writing a file.
#[derive(Debug, Error)]
pub enum IoError {
    /// The operating system refused (missing file, permissions, …).
    #[error("{}: {cause}", path.display())]
    Os {
        /// The file.
        path: PathBuf,
        /// The underlying error (shown in the message, so not also chained as a source).
        cause: std::io::Error,
    },

    /// The text is not a valid file of the expected kind.
    #[error("{}:{line}:{column}: {message}", path.display())]
    Parse {
        /// The file.
        path: PathBuf,
        /// Line number, 1-based.
        line: usize,
        /// Column (character position), 1-based.
        column: usize,
        /// What is wrong, naming the field when there is one.
        message: String,
    },

    /// A binary file that is not a valid file of its format (e.g. a malformed C3D file).
    #[error("{}: {message}", path.display())]
    Format {
        /// The file.
        path: PathBuf,
        /// What is wrong.
        message: String,
    },

    /// A path refused before anything is read or written (a device given as an input, an
    /// output that is also an input, a folder where a file is meant, a file over the size
    /// limit, an output another process holds).
    #[error("{}: {reason}", path.display())]
    Refused {
        /// The path.
        path: PathBuf,
        /// Why, and what to do instead.
        reason: String,
    },

    /// The file parsed, but its contents are not valid data (e.g. time not increasing).
    #[error("{}: {cause}", path.display())]
    Data {
        /// The file.
        path: PathBuf,
        /// The core error (shown in the message).
        cause: impulso_core::Error,
    },
}

impl IoError {
    /// Wraps a core error with the file it came from.
    pub fn data(path: impl Into<PathBuf>, cause: impulso_core::Error) -> Self {
        IoError::Data {
            path: path.into(),
            cause,
        }
    }

    /// Wraps an OS error with the file it came from.
    pub fn os(path: impl Into<PathBuf>, cause: std::io::Error) -> Self {
        IoError::Os {
            path: path.into(),
            cause,
        }
    }
}
