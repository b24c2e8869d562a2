//! Importers that turn other formats into [`World`](crate::world::World)s:
//! Gazebo SDF worlds ([`sdf`]) and Moving AI octile grids ([`movingai`]); and ROS
//! map_server maps into [`OccupancyMap`](crate::occupancy::OccupancyMap)s
//! ([`rosmap`]).
//!
//! Importers are pure: they take text and return a world or an [`ImportError`]
//! naming what was wrong (the model, the line); reading files is the caller's job.

pub mod movingai;
pub mod rosmap;
pub mod sdf;

use crate::world::WorldError;

/// Why a file could not be imported.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ImportError {
    /// The XML itself is malformed.
    #[error("malformed XML: {0}")]
    Xml(String),
    /// The SDF is well-formed XML but not a usable world; the message names the
    /// model or element.
    #[error("SDF: {0}")]
    Sdf(String),
    /// A Moving AI `.map` or `.scen` file breaks its format; the message names the line.
    #[error("Moving AI: {0}")]
    MovingAi(String),
    /// The imported world fails validation.
    #[error("imported world is invalid: {0}")]
    World(#[from] WorldError),
}
