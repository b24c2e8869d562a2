//! Drive sessions, the control stream's operations: a robot that pathlab does
//! not simulate opens one with its figures, a planner and a goal, then is
//! answered one command an observation by the run loop's own robot side
//! ([`pathlab_core::drive::Session`]). Sessions are admitted under
//! `--max-drive-sessions`, each step runs on the blocking pool, and a
//! malformed observation is refused naming its field.

use super::{blocking, ApiError, Service, WorldRef};
use pathlab_core::drive::{Answer, LaserScan, Observation, Session};
use pathlab_core::geometry::Point;
use pathlab_core::run::Params;
use pathlab_core::sim::robot::Robot;
use pathlab_core::world::Bounds;

/// What opens a drive session.
#[derive(Clone, Debug)]
pub struct DriveOpen {
    /// The robot's figures and the planner's parameters, resolved.
    pub params: Params,
    /// A registry planner.
    pub planner: String,
    /// The goal (required without `world_id`).
    pub goal: Option<Point>,
    /// Overrides `params.sim.goal_tolerance`.
    pub goal_tolerance: Option<f64>,
    /// The region the map covers (required without `world_id`).
    pub bounds: Option<Bounds>,
    /// A stored or built-in world: bounds, goal and (for the oracle) obstacles.
    pub world_id: Option<String>,
    /// The run identity the planner's draws come from.
    pub seed: u64,
    /// Its world name (default: the world's, or `drive`).
    pub run_world: Option<String>,
    /// Its run index.
    pub run_index: u32,
}

/// One observation as the robot reports it.
#[derive(Clone, Debug)]
pub struct DriveObservation {
    /// The robot's clock (s).
    pub t: f64,
    /// Odometry's pose and velocity.
    pub robot: Robot,
    /// The scans that arrived, oldest first.
    pub scans: Vec<LaserScan>,
}

/// A drive session's place under `--max-drive-sessions`, taken when its
/// stream starts (before its open arrives) and held until it ends.
pub struct DrivePermit {
    _held: tokio::sync::OwnedSemaphorePermit,
}

/// An open drive session: the robot side and its admission permit.
pub struct DriveSession {
    session: Box<Session>,
    /// Scans received and observations answered.
    pub scans: u32,
    /// Observations answered.
    pub steps: u64,
    _permit: DrivePermit,
}

impl DriveSession {
    /// The planner's counters so far.
    pub fn stats(&self) -> pathlab_core::planners::PlannerStats {
        self.session.stats()
    }
}

/// What an open session starts from.
#[derive(Clone, Debug)]
pub struct DriveStart {
    /// Every parameter as the session uses it.
    pub params: Params,
    /// Whether the planner steers itself.
    pub steers: bool,
    /// The goal.
    pub goal: Point,
}

impl Service {
    /// A place for a drive session; `QueueFull` past the session cap.
    pub fn admit_drive(&self) -> Result<DrivePermit, ApiError> {
        self.accepting()?;
        Ok(DrivePermit {
            _held: self.drives.enter()?,
        })
    }

    /// Drive sessions open now (admitted, opened or not).
    pub(crate) fn drive_sessions_open(&self) -> usize {
        self.drives.held()
    }

    /// Opens a drive session in the place `permit` holds.
    pub async fn open_drive(
        &self,
        permit: DrivePermit,
        open: DriveOpen,
    ) -> Result<(DriveSession, DriveStart), ApiError> {
        let mut params = open.params;
        if let Some(tolerance) = open.goal_tolerance {
            if !(tolerance > 0.0 && tolerance.is_finite()) {
                return Err(ApiError::invalid(format!(
                    "open.goal_tolerance must be above 0 and finite (got {tolerance})"
                )));
            }
            params.sim.goal_tolerance = tolerance;
        }
        params
            .validate()
            .map_err(|e| ApiError::invalid(format!("open.params: {e}")))?;
        if !pathlab_core::planners::names().any(|n| n == open.planner) {
            return Err(ApiError::invalid(format!(
                "open.planner {:?} is not a planner; expected one of {}",
                open.planner,
                pathlab_core::planners::names()
                    .collect::<Vec<_>>()
                    .join(", ")
            )));
        }
        let world = match &open.world_id {
            Some(id) => {
                let mut world = self.resolve(WorldRef::Id(id.clone())).await?;
                if let Some(goal) = open.goal {
                    if !world.bounds.contains(goal, 0.0) {
                        return Err(ApiError::invalid(format!(
                            "open.goal {goal:?} is outside world {id}'s bounds"
                        )));
                    }
                    world.goal = goal;
                }
                if let Some(bounds) = open.bounds {
                    world.bounds = bounds;
                }
                world
            }
            None => {
                if open.planner == "oracle" {
                    return Err(ApiError::invalid(
                        "open.planner oracle reads the true world: name one with open.world_id",
                    ));
                }
                let bounds = open.bounds.ok_or_else(|| {
                    ApiError::invalid("open.bounds is required without open.world_id")
                })?;
                let goal = open.goal.ok_or_else(|| {
                    ApiError::invalid("open.goal is required without open.world_id")
                })?;
                pathlab_core::drive::open_world("drive", bounds, goal)
                    .map_err(|e| ApiError::invalid(format!("open.{e}")))?
            }
        };
        let mut world = world;
        if let Some(name) = open.run_world {
            if !super::types::is_world_id(&name) {
                return Err(ApiError::invalid(format!(
                    "open.run_world {name:?} must be 1 to 64 letters, digits, '.', '_' or '-', \
                     starting with a letter or digit"
                )));
            }
            world.name = name;
        }
        let (planner, seed, run_index) = (open.planner, open.seed, open.run_index);
        let start = DriveStart {
            params: params.clone(),
            steers: false,
            goal: world.goal,
        };
        let session = blocking("opening the drive session", move || {
            Session::new(&world, &planner, &planner, seed, run_index, &params)
        })
        .await?
        .map_err(|e| ApiError::invalid(format!("open: {e}")))?;
        let start = DriveStart {
            steers: session.steers(),
            ..start
        };
        Ok((
            DriveSession {
                session: Box::new(session),
                scans: 0,
                steps: 0,
                _permit: permit,
            },
            start,
        ))
    }

    /// One observation; an error (the field it names) ends the session.
    pub async fn drive_step(
        &self,
        mut drive: DriveSession,
        obs: DriveObservation,
    ) -> Result<(DriveSession, Answer), ApiError> {
        blocking("the drive step", move || {
            let refused = |e: pathlab_core::drive::ObservationError| {
                ApiError::invalid(format!("observation.{e}"))
            };
            let scans = obs
                .scans
                .iter()
                .enumerate()
                .map(|(i, laser)| {
                    drive
                        .session
                        .scan_of(laser, &obs.robot, &format!("scans[{i}]"))
                })
                .collect::<Result<Vec<_>, _>>()
                .map_err(refused)?;
            let n = scans.len() as u32;
            let answer = drive
                .session
                .step(&Observation {
                    t: obs.t,
                    robot: obs.robot,
                    scans,
                })
                .map_err(refused)?;
            drive.scans = drive.scans.saturating_add(n);
            drive.steps += 1;
            Ok((drive, answer))
        })
        .await?
    }
}
