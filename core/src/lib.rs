#![doc = include_str!("../../README.md")]
#![no_std]
#![forbid(unsafe_code)]
#![deny(
    missing_docs,
    missing_debug_implementations,
    trivial_numeric_casts,
    clippy::float_arithmetic
)]

pub mod math;
pub mod mesh;
#[allow(clippy::float_arithmetic)]
pub mod setup;
