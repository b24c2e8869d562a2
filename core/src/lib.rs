//! pathlab-core: the domain of pathlab, with no I/O, no async and no global state.
//!
//! The service crate (`pathlab`: store, worker, REST, gRPC, CLI) translates and
//! calls in; nothing here knows it exists. Its normal dependencies are the
//! numerical and parsing crates only: no tokio, sqlx, axum, tonic, hyper,
//! tracing-subscriber, prometheus-client or utoipa (the last behind the `schema`
//! feature, which only the service turns on, for its OpenAPI document).
//!
//! # Layout
//!
//! * [`burger`]: the robot's physical figures (docs/robots.md).
//! * [`jackal`]: the Clearpath Jackal's figures as BARN runs it, each with its source.
//! * [`geometry`]: points, oriented boxes, circles, exact distances (via `parry2d`).
//! * [`world`]: the world model, its validation, and the built-in worlds.
//! * [`import`]: Gazebo SDF and Moving AI importers, text in, world out; ROS
//!   map_server maps (YAML + PGM/PNG bytes) into occupancy maps.
//! * [`metrics`]: the paper's metrics and the exact ones (docs/metrics.md).
//! * [`names`]: unit variants' JSON names, from their serde attributes.
//! * [`occupancy`]: occupancy maps shaped like ROS's `nav_msgs/OccupancyGrid`.
//! * [`paths`]: path queries on them: exact distance-transform inflation, a grid
//!   search, line-of-sight shortening; incremental sessions (D* Lite repairs as
//!   the map changes).
//! * [`analysis`]: Pareto fronts, the paper's best rule, t-tests, rank tests,
//!   effect sizes, intervals.
//! * [`grid`]: the 8-connected occupancy grid, rasterised from a world or a map.
//! * [`search`]: A*, Fringe Search, D* Lite and Jump Point Search, one file each,
//!   one signature.
//! * [`visibility`]: exact shortest paths among boxes and circles (the oracle).
//! * [`param`]: [`param::ParamError`], a parameter that is wrong, by its path.
//! * [`seed`]: per-run random generators derived from the run's identity.
//! * [`integral`]: JSON integers as JSON Schema counts them (`5.0` is 5).
//! * [`sim`]: the robot: kinematics, controller, skid-steer dynamics, LiDAR,
//!   occupancy mapping.
//! * [`planners`]: the `Planner` trait, PSOFS / PSOA / PSOD, grid baselines, oracle.
//! * [`exchange`]: what both sides of a run share, below both: its settings,
//!   the observation and the answer of a control period, its endings.
//! * [`drive`]: the robot's side of a run on its own (a [`drive::Session`]:
//!   observations in, commands out), which the run loop and the service's
//!   control stream both call.
//! * [`run`]: one run, the loop that ties robot, map and planner together
//!   (the world side, calling a [`drive::Session`]).
//! * [`experiment`]: worlds x planners x runs, Pareto fronts and t-test tables.
//! * [`comparison`]: rank tests, effect sizes, intervals and Holm per world (docs/statistics.md).
//! * [`paper`]: the paper's nine published best paths and solutions, as data.
//! * [`movebase`]: BARN's baseline stack (move_base, NavFn, DWA, costmap_2d; docs/movebase.md).
//! * [`barn`]: the BARN benchmark's reference paths (`.npy`) and score (docs/barn.md).
//! * [`profile`]: robot profiles (Burger, Jackal): each robot's simulation defaults.
//!
//! Each module has its own `thiserror` error type; only the service turns them
//! into messages, exit codes, HTTP statuses and gRPC codes.

#![warn(missing_docs)]

/// The book's page on the library (docs/library.md): its Rust snippets run as
/// this crate's doctests.
#[cfg(doctest)]
#[doc = include_str!("../../docs/library.md")]
pub struct BookLibraryPage;

pub mod analysis;
pub mod barn;
pub mod burger;
pub mod comparison;
pub mod drive;
pub mod exchange;
pub mod experiment;
pub mod geometry;
pub mod grid;
pub mod import;
pub mod integral;
pub mod jackal;
pub mod metrics;
pub mod movebase;
pub mod names;
pub mod occupancy;
pub mod paper;
pub mod param;
pub mod paths;
pub mod planners;
pub mod profile;
pub mod run;
#[cfg(feature = "schema")]
pub mod schema;
pub mod search;
pub mod seed;
pub mod sim;
pub mod visibility;
pub mod world;
