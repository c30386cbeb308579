//! Integration tests of `impulso-model`, one binary: CEINMS 0.9 reproduced through prescribed
//! geometry, subject files, the gait2392 subject from the `.osim`, the drives, step against
//! batch, and the smoke check on the CEINMS-RT calibrated subject.

#![allow(clippy::unwrap_used)] // test helpers outside #[test] functions

mod ceinms;
mod common;
mod drives;
mod gait2392;
mod properties;
mod smoke;
mod subject;
