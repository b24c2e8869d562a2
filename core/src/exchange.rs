//! What both sides of a run share, below both: the world side (the run loop,
//! [`crate::run`], or any simulator that speaks the control stream) and the
//! robot side ([`crate::drive`]'s session). A run's settings ([`Params`]),
//! what the world side hands the robot each control period ([`Observation`])
//! and what it answers ([`Answer`]), how a run ends ([`Outcome`]) and why one
//! cannot start ([`RunError`]). Both sides import these from here, so neither
//! imports the other's (`run` uses `drive`'s session; `drive` knows nothing of
//! the loop). `run` and `drive` re-export them under their old paths.

use crate::geometry::Point;
use crate::param::ParamError;
use crate::planners::PlannerConfig;
use crate::sim::lidar::Scan;
use crate::sim::robot::Robot;
use crate::sim::SimConfig;
use serde::{Deserialize, Serialize};

/// Settings of a run: simulation and planner parameters.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "schema", derive(utoipa::ToSchema))]
#[serde(default, deny_unknown_fields)]
pub struct Params {
    /// Simulation settings.
    pub sim: SimConfig,
    /// Planner parameters.
    pub planner: PlannerConfig,
}

impl Params {
    /// Checks every setting; the error names the field.
    pub fn validate(&self) -> Result<(), ParamError> {
        self.sim.validate()?;
        self.planner.validate()
    }
}

/// How a run ended.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[cfg_attr(feature = "schema", derive(utoipa::ToSchema))]
#[serde(rename_all = "snake_case")]
pub enum Outcome {
    /// Within the goal tolerance.
    Reached,
    /// The footprint touched a box or the bounds.
    Collision,
    /// The simulated time limit passed.
    Timeout,
    /// No progress toward the goal for too long.
    Stuck,
    /// The planner knew no way to the goal.
    NoPath,
    /// The robot stopped where it believed the goal was, and it was not
    /// within the goal tolerance: its believed pose had drifted (odometry
    /// noise), or a steering planner's own tolerance is looser than the
    /// run's (`dwa`'s 0.25 m against the Burger's 0.1 m).
    Missed,
}

impl Outcome {
    /// The outcome's name, as in JSON.
    pub fn name(self) -> &'static str {
        crate::names::serde_name(&self)
    }

    /// Every outcome, success first, then the failures in [`Outcome::FAILURES`]'s order.
    pub const ALL: [Outcome; 6] = [
        Outcome::Reached,
        Outcome::Collision,
        Outcome::Timeout,
        Outcome::Stuck,
        Outcome::NoPath,
        Outcome::Missed,
    ];

    /// Every way a run can fail, in the order reports list them.
    pub const FAILURES: [Outcome; 5] = [
        Outcome::Collision,
        Outcome::Timeout,
        Outcome::Stuck,
        Outcome::NoPath,
        Outcome::Missed,
    ];
}

/// Why a run could not start.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum RunError {
    /// A parameter is unusable.
    #[error("invalid parameter: {0}")]
    Params(#[from] ParamError),
    /// The planner could not be built (unknown name, or the oracle finds no path).
    #[error(transparent)]
    Planner(#[from] crate::planners::CreateError),
    /// The robot side refused an observation or could not be reached.
    #[error("the robot side failed: {0}")]
    Pilot(String),
}

/// What the robot side is handed each control period.
#[derive(Clone, Debug, PartialEq)]
pub struct Observation {
    /// The robot's clock (s); never earlier than the last observation's.
    pub t: f64,
    /// The pose and velocity odometry gives (the robot's belief).
    pub robot: Robot,
    /// The scans that arrived since the last observation, oldest first, each
    /// placed in the odometry frame where the robot believed it was when the
    /// scan was taken.
    pub scans: Vec<Scan>,
}

/// Why a session ended without arriving.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Failure {
    /// The planner knows no way to the goal (or the stack aborted).
    NoPath,
    /// No progress toward the goal for `sim.stuck_time`, or the planner's
    /// decisions ran out (`sim.max_decisions`).
    Stuck,
    /// `sim.time_limit` passed since the first observation.
    Timeout,
}

impl Failure {
    /// The failure as the run's outcome.
    pub fn outcome(self) -> Outcome {
        match self {
            Failure::NoPath => Outcome::NoPath,
            Failure::Stuck => Outcome::Stuck,
            Failure::Timeout => Outcome::Timeout,
        }
    }
}

/// The robot side's answer to one observation.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Reply {
    /// Command these velocities (m/s, rad/s).
    Drive(f64, f64),
    /// No new command: the last one holds (a stack between its cycles).
    Hold,
    /// The robot reached its turning point and no time passed for the
    /// planner: it decides again from the next observation (a simulator
    /// observes again at the same time, as the run loop does).
    Again,
    /// At the goal, by the session's pose (or by the stack's own tolerance).
    Arrived,
    /// The session is over.
    Failed(Failure),
}

/// A [`Reply`] and what came with it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Answer {
    /// The command or the end.
    pub reply: Reply,
    /// The planner chose a new turning point at this observation (the run's
    /// path records the robot's position there).
    pub new_waypoint: bool,
    /// The turning point it is driving to, for a waypoint planner.
    pub waypoint: Option<Point>,
    /// A navigation stack is running a recovery behaviour.
    pub recovering: bool,
}

impl Answer {
    /// The reply alone: no new waypoint, none held, no recovery.
    pub(crate) fn of(reply: Reply) -> Answer {
        Answer {
            reply,
            new_waypoint: false,
            waypoint: None,
            recovering: false,
        }
    }

    /// Whether the session is over.
    pub fn ends(&self) -> bool {
        matches!(self.reply, Reply::Arrived | Reply::Failed(_))
    }
}
