//! pathlab's integration tests, as one binary: one module per area (the
//! service over REST, gRPC, the control stream, the store, the CLI...), the
//! helpers in `tests/common` compiled once and linked once with the whole
//! service (docs/tests.md). `cargo test` runs them with the rest; one area
//! alone: `cargo test -p pathlab --test it service::`.

#[path = "../common/mod.rs"]
mod common;

mod api_contract;
mod browser;
mod cli;
mod cluster;
mod contract;
mod docker_context;
mod drive;
mod durability;
mod experiment;
mod grpc;
mod modules;
mod mujoco;
mod paths;
mod python_clients;
mod service;
mod simulate;
mod store;
