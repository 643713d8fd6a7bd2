//! Fuzzes the point-file parser (D2) and what is built on it: see [`checks::point_file`].
#![no_main]

// Each target calls one of the shared checks.
#[allow(dead_code)]
#[path = "../checks.rs"]
mod checks;

libfuzzer_sys::fuzz_target!(|data: &[u8]| checks::point_file(data));
