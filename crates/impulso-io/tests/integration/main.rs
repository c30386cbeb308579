//! Integration tests of impulso-io: every fixture parses; the parsers round-trip and never panic.

#![allow(clippy::unwrap_used)]

mod fixtures;
mod parser_properties;
