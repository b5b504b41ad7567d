//! Support code shared by glisten's cross-crate tests and benchmarks.

pub mod obj;
