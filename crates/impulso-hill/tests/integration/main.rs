//! Integration tests of `impulso-hill`: CEINMS 0.9's stiff-tendon run and OpenSim 4.6's
//! Thelen2003 equilibria (independent references), the elastic solver's force balance, and the
//! invariants (proptest).

#![allow(clippy::unwrap_used)]

mod ceinms;
mod common;
mod elastic;
mod lanes;
mod millard;
mod opensim;
mod properties;
