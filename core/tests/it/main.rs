//! pathlab-core's integration tests, as one binary: one module per area (the
//! searches against the `pathfinding` crate, the outside data, scipy, the
//! fuzz corpus, the records held to their bytes), the helpers in
//! `core/tests/common` compiled once (docs/tests.md).

#[path = "../common/mod.rs"]
mod common;

mod cross_check;
mod fuzz_corpus;
mod outside_data;
mod records_unchanged;
mod stats_scipy;
