//! Where a block of columns of a matrix of signals came from: the vocabulary shared by the
//! factorisation (which builds V from stances and recordings) and the primitives (which cut the
//! factors' time courses H back into the same blocks). `impulso synergies` writes the table as
//! `segments.csv`, `impulso primitives` reads it.

/// One block of columns: a time-normalised stance or a whole recording.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Segment {
    /// The source file (its path as the user gave it).
    pub source: String,
    /// The trial (the file stem).
    pub trial: String,
    /// First instant of the block in the source, s.
    pub start_s: f64,
    /// Last instant of the block in the source, s.
    pub end_s: f64,
    /// Its first column (in V and in H).
    pub first_sample: usize,
    /// How many columns.
    pub n_samples: usize,
    /// True for a time-normalised stance, false for a whole recording at its own sample times.
    pub normalised: bool,
}
