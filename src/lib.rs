//! pathlab: the service and command line around [`pathlab_core`].
//!
//! pathlab reproduces, and goes beyond, the PSOFS paper (Ab Wahab et al., IEEE
//! Access 2020): a TurtleBot3 Burger crossing unknown indoor worlds while hybrid
//! PSO planners choose its path, scored on length, smoothness and safety. The
//! domain (worlds, geometry, simulation, search, planners, metrics, analysis) is
//! the `pathlab-core` crate in `core/`, which does no I/O and no async; this crate
//! holds the edges, which translate and call in:
//!
//! * [`cli`] and [`report`]: the command line, files in, JSON and tables out.
//! * [`plots`] and [`html`]: maps, paths, Pareto projections and box plots as SVG
//!   text, and every HTML page pathlab writes (reports and the dashboard).
//! * [`store`]: SQLite or PostgreSQL (sqlx): worlds, maps, experiments, runs; the
//!   runs table is the durable job queue, with leases, fencing and fair claims.
//! * [`job`]: what the worker pool and the API share: the submitted experiment,
//!   its status, and the spec's versioned stored form.
//! * [`signals`]: shutdown, progress, queue wake-ups and worker load, within one
//!   process.
//! * [`worker`]: the worker pool that claims queued runs in small batches, renews
//!   their leases, executes them off the async runtime and stores each at once.
//! * [`listen`]: progress across processes (PostgreSQL LISTEN/NOTIFY).
//! * [`api`]: the service's operations shared by [`api::http`] (axum, REST under
//!   `/v1`) and [`api::grpc`] (tonic, with health and reflection).
//! * [`server`]: `pathlab serve` and `pathlab worker`: start-up, listeners, and
//!   shutdown in one place.
//! * [`telemetry`]: the Prometheus metrics behind `GET /metrics`.
//! * [`health`]: `pathlab health`, the container's readiness probe.
//!
//! Each layer has its own `thiserror` error type; only the edges turn them into
//! messages, exit codes, HTTP statuses and gRPC codes. See `ARCHITECTURE.md` for
//! the invariants that hold across modules.

#![warn(missing_docs)]

pub mod api;
pub mod cli;
pub mod health;
pub mod html;
pub mod job;
pub mod listen;
pub mod plots;
pub mod report;
pub mod server;
pub mod signals;
pub mod store;
pub mod telemetry;
pub mod worker;
