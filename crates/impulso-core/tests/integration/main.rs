//! Integration tests of impulso-core: splines against scipy, and the invariants (proptest).

#![allow(clippy::unwrap_used)]

mod properties;
mod spline_reference;
