//! Integration tests of impulso-ceinms against CEINMS 0.9's own files and outputs
//! (`fixtures/ceinms-reference`) and CEINMS-RT's subject files (`fixtures/ceinmsrt-lowerlimb`).

#![allow(clippy::unwrap_used)]

mod calibrate;
mod common;
mod engine;
mod files;
mod hybrid;
mod model;
mod modes;
mod output;
mod reproduce;
