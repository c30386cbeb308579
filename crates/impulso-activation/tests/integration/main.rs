//! Integration tests of `impulso-activation`: CEINMS 0.9's own run (an independent reference)
//! and the filter's invariants (proptest).

#![allow(clippy::unwrap_used)]

mod ceinms;
mod properties;
