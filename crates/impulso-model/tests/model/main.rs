//! Integration tests of `impulso-model`, one binary: CEINMS 0.9 reproduced through prescribed
//! geometry, subject files, the gait2392 subject from the `.osim`, the drives, step against
//! batch. (The smoke check on the CEINMS-RT calibrated subject reads CEINMS files, so it is in
//! `impulso-ceinms`'s tests.)

#![allow(clippy::unwrap_used)] // test helpers outside #[test] functions

mod ceinms;
mod common;
mod drives;
mod gait2392;
mod hybrid;
mod properties;
mod rajagopal;
mod subject;
