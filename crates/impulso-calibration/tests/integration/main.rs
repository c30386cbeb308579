//! Integration tests of impulso-calibration: synthetic subjects made by the model from known
//! parameters (recovery, bounds, resume, caching), and CEINMS 0.9's own objective values.

#![allow(clippy::unwrap_used)] // test helpers outside #[test] functions

mod ceinms;
mod common;
mod geometry;
mod mutation;
mod synthetic;
