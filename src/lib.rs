//! pathlab: path-planning experiments for mobile robots.
//!
//! pathlab reproduces, and goes beyond, the PSOFS paper (Ab Wahab et al., IEEE
//! Access 2020): a TurtleBot3 Burger crossing unknown indoor worlds while hybrid
//! PSO planners choose its path, scored on length, smoothness and safety.
//!
//! # Layout
//!
//! The crate is a pure core with thin edges. The core does no I/O and no async:
//!
//! * [`burger`]: the robot's physical figures (SPEC §2).
//! * [`geometry`]: points, oriented boxes, exact distances (via `parry2d`).
//! * [`world`]: the world model, its validation, and the built-in worlds.
//! * [`import`]: Gazebo SDF and Moving AI importers, text in, world out; ROS
//!   map_server maps (YAML + PGM/PNG) into occupancy maps.
//! * [`metrics`]: the paper's metrics and the exact ones (SPEC §3).
//! * [`occupancy`]: occupancy maps shaped like ROS's `nav_msgs/OccupancyGrid`.
//! * [`paths`]: path queries on them: exact distance-transform inflation, a grid
//!   search, line-of-sight shortening; incremental sessions (D* Lite repairs as
//!   the map changes).
//! * [`analysis`]: Pareto fronts, the paper's best rule, t-tests.
//! * [`grid`]: the 8-connected occupancy grid, rasterised from a world or a map.
//! * [`search`]: A*, Fringe Search, D* Lite and Jump Point Search, one file each,
//!   one signature.
//! * [`visibility`]: exact shortest paths among boxes (the oracle).
//! * [`seed`]: per-run random generators derived from the run's identity.
//! * [`integral`]: JSON integers as JSON Schema counts them (`5.0` is 5).
//! * [`sim`]: the Burger: kinematics, controller, LiDAR, occupancy mapping.
//! * [`planners`]: the `Planner` trait, PSOFS / PSOA / PSOD, grid baselines, oracle.
//! * [`run`]: one run, the loop that ties robot, map and planner together.
//! * [`experiment`]: worlds x planners x runs, Pareto fronts and t-test tables.
//! * [`comparison`]: rank tests, effect sizes, intervals and Holm per world (SPEC §6).
//! * [`plots`]: maps, paths, Pareto projections and box plots as SVG text.
//! * [`html`]: the experiment report as HTML (dashboard and `reproduce --html`).
//! * [`paper`]: the paper's nine published best paths and solutions, as data.
//! * [`barn`]: the BARN benchmark's reference paths (`.npy`) and score (SPEC §5).
//! * [`profile`]: robot profiles (Burger, Jackal): each robot's simulation defaults.
//!
//! The edges translate and call in; they alone do I/O and async:
//!
//! * [`cli`] and [`report`]: the command line, files in, JSON and tables out.
//! * [`store`]: SQLite or PostgreSQL (sqlx): worlds, experiments, runs; the runs
//!   table is the durable job queue, with leases, fencing and fair claims.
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
//! messages, exit codes, HTTP statuses and gRPC codes. See `ARCHITECTURE.md` for the invariants that hold
//! across modules.

#![warn(missing_docs)]

pub mod analysis;
pub mod api;
pub mod barn;
pub mod burger;
pub mod cli;
pub mod comparison;
pub mod experiment;
pub mod geometry;
pub mod grid;
pub mod health;
pub mod html;
pub mod import;
pub mod integral;
pub mod listen;
pub mod metrics;
pub mod occupancy;
pub mod paper;
pub mod paths;
pub mod planners;
pub mod plots;
pub mod profile;
pub mod report;
pub mod run;
pub mod search;
pub mod seed;
pub mod server;
pub mod sim;
pub mod store;
pub mod telemetry;
pub mod visibility;
pub mod worker;
pub mod world;
