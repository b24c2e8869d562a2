//! Simulation episodes, the simulation stream's operations: a planner pathlab
//! does not run (the client's) drives pathlab's simulated robot through a
//! world. The run is the run loop's own ([`pathlab_core::run::execute_with`]),
//! on a blocking thread of its own, with a robot side that hands each
//! observation to the client and waits for its command
//! ([`pathlab_core::run::Refereed`]: the referee and the robot's limits of
//! pathlab's own planners). Episodes are admitted under `--max-episodes`; one
//! that names an experiment fills the run the experiment keeps for it, and
//! only a finished run is stored.

use super::{ApiError, ErrorKind, Service, WorldRef};
use crate::store::SlotState;
use pathlab_core::drive::{Answer, LaserScan};
use pathlab_core::planners::PlannerStats;
use pathlab_core::profile::RobotProfile;
use pathlab_core::run::{execute_with, oracle_length, Params, Refereed, RunError, RunRecord};
use pathlab_core::sim::robot::Robot;
use pathlab_core::world::World;

/// What opens an episode.
#[derive(Clone, Debug)]
pub struct EpisodeOpen {
    /// A stored or built-in world; with `experiment_id`, one of its worlds.
    pub world_id: String,
    /// The robot asked for (`None`: unset).
    pub robot: Option<RobotProfile>,
    /// The parameters asked for, resolved over the robot's (`None`: unset).
    pub params: Option<Params>,
    /// The run's seed (`None`: unset).
    pub seed: Option<u64>,
    /// The run's index.
    pub run_index: u32,
    /// The planner's label.
    pub planner: String,
    /// The experiment to store the run in.
    pub experiment_id: Option<String>,
    /// The planner chooses turning points (it does not steer every period).
    pub waypoints: bool,
}

/// What the robot senses, on its way to the client.
#[derive(Clone, Debug)]
pub struct EpisodeObservation {
    /// The robot's clock (s).
    pub t: f64,
    /// Odometry's pose and velocity.
    pub robot: Robot,
    /// The scans that arrived, oldest first, each placed where the robot
    /// believed it was when it was taken.
    pub scans: Vec<LaserScan>,
}

/// The client's answer to an observation.
#[derive(Clone, Debug)]
pub struct EpisodeCommand {
    /// The command or the planner's own end.
    pub answer: Answer,
    /// The planner's counters, when it reports them.
    pub stats: Option<PlannerStats>,
}

/// What comes after a command.
#[derive(Debug)]
pub enum EpisodeStep {
    /// The robot senses this, one control period on.
    Observation(EpisodeObservation),
    /// The run is over: its record, and the experiment it was stored in.
    End {
        /// The run's record.
        record: Box<RunRecord>,
        /// Where it was stored.
        stored_in: Option<String>,
    },
}

/// An episode's place under `--max-episodes`, taken when its stream starts
/// and held until it ends.
pub struct EpisodePermit {
    _held: tokio::sync::OwnedSemaphorePermit,
}

/// The episode as it runs.
#[derive(Clone, Debug)]
pub struct EpisodeStart {
    /// Every parameter as the run uses it.
    pub params: Params,
    /// The world (its name is the run's; its bounds, start and goal).
    pub world: World,
    /// The run's seed.
    pub seed: u64,
    /// The run's index in its identity (with the seed).
    pub index: u32,
}

/// An open episode: the channels to its run's thread, and its place.
pub struct Episode {
    observations: tokio::sync::mpsc::Receiver<EpisodeObservation>,
    commands: std::sync::mpsc::SyncSender<EpisodeCommand>,
    run: Option<tokio::task::JoinHandle<Result<RunRecord, RunError>>>,
    /// The experiment, and the run index in it.
    slot: Option<(String, u32)>,
    _permit: EpisodePermit,
}

/// Why the run's thread stopped asking: the client's side is gone.
const GONE: &str = "the episode's client went away";

/// What a run needs to start: the world, the rules, the identity, and the
/// experiment's slot.
struct Resolved {
    world: World,
    params: Params,
    seed: u64,
    index: u32,
    slot: Option<(String, u32)>,
}

impl Service {
    /// A place for an episode; `QueueFull` past the cap.
    pub fn admit_episode(&self) -> Result<EpisodePermit, ApiError> {
        self.accepting()?;
        Ok(EpisodePermit {
            _held: self.episodes.enter()?,
        })
    }

    /// Opens an episode in the place `permit` holds and starts its run; the
    /// first [`episode_step`](Self::episode_step) (without a command) gives
    /// the first observation.
    pub async fn open_episode(
        &self,
        permit: EpisodePermit,
        open: EpisodeOpen,
    ) -> Result<(Episode, EpisodeStart), ApiError> {
        if !crate::job::is_planner_label(&open.planner) {
            return Err(ApiError::invalid(format!(
                "open.planner {:?} must be 1 to 64 letters, digits, '.', '_', '+' or '-', \
                 starting with a letter or digit (the planner's label)",
                open.planner
            )));
        }
        if open.world_id.is_empty() {
            return Err(ApiError::invalid(
                "open.world_id is required: a stored or built-in world",
            ));
        }
        let r = match &open.experiment_id {
            Some(id) => self.episode_slot(id, &open).await?,
            None => {
                let world = self.resolve(WorldRef::Id(open.world_id.clone())).await?;
                let params = match open.params {
                    Some(p) => p,
                    None => open.robot.unwrap_or_default().params(),
                };
                let seed = open.seed.unwrap_or(1);
                Resolved {
                    world,
                    params,
                    seed,
                    index: open.run_index,
                    slot: None,
                }
            }
        };
        r.params
            .validate()
            .and_then(|()| r.params.sim.check_map_size(&r.world.bounds))
            .map_err(|e| ApiError::invalid(format!("open.params: {e}")))?;
        let start = EpisodeStart {
            params: r.params.clone(),
            world: r.world.clone(),
            seed: r.seed,
            index: r.index,
        };
        let (observe, observations) = tokio::sync::mpsc::channel(1);
        let (commands, commanded) = std::sync::mpsc::sync_channel::<EpisodeCommand>(1);
        let (world, params, planner) = (r.world, r.params, open.planner);
        let (seed, index, steers) = (r.seed, r.index, !open.waypoints);
        let run = tokio::task::spawn_blocking(move || {
            let sim = params.sim.clone();
            let ask = |obs: &pathlab_core::drive::Observation, taken_at: &[Robot]| {
                let scans = obs
                    .scans
                    .iter()
                    .zip(taken_at)
                    .map(|(scan, at)| LaserScan::of(scan, &sim, at))
                    .collect();
                observe
                    .blocking_send(EpisodeObservation {
                        t: obs.t,
                        robot: obs.robot,
                        scans,
                    })
                    .map_err(|_| RunError::Pilot(GONE.into()))?;
                let c = commanded.recv().map_err(|_| RunError::Pilot(GONE.into()))?;
                Ok((c.answer, c.stats))
            };
            let oracle = oracle_length(&world, &params.planner);
            let mut pilot = Refereed::new(&world, &params, steers, ask);
            execute_with(&world, &planner, seed, index, &params, oracle, &mut pilot)
        });
        Ok((
            Episode {
                observations,
                commands,
                run: Some(run),
                slot: r.slot,
                _permit: permit,
            },
            start,
        ))
    }

    /// The run an episode that names experiment `id` fills: the experiment's
    /// world, robot, parameters and seed, its run index, checked to be an
    /// external planner's run still waiting.
    async fn episode_slot(&self, id: &str, open: &EpisodeOpen) -> Result<Resolved, ApiError> {
        let row = self.store.experiment(id).await?.ok_or_else(|| {
            ApiError::not_found(format!("open.experiment_id: no experiment with id {id:?}"))
        })?;
        if row.cancelled_at.is_some() {
            return Err(ApiError::new(
                ErrorKind::Conflict,
                format!("experiment {id} was cancelled: its runs are not stored"),
            ));
        }
        let spec = row.spec;
        for (field, set) in [
            ("robot", open.robot.is_some()),
            ("params", open.params.is_some()),
            ("seed", open.seed.is_some()),
        ] {
            if set {
                return Err(ApiError::invalid(format!(
                    "open.{field}: an experiment's runs take the experiment's; leave it unset"
                )));
            }
        }
        if !spec.external.contains(&open.planner) {
            return Err(ApiError::invalid(format!(
                "open.planner {:?} is not one of experiment {id}'s external planners ({})",
                open.planner,
                if spec.external.is_empty() {
                    "it has none".to_string()
                } else {
                    spec.external.join(", ")
                }
            )));
        }
        let worlds = self.store.experiment_worlds(id).await?.unwrap_or_default();
        let Some(world) = worlds.iter().find(|w| w.name == open.world_id).cloned() else {
            return Err(ApiError::invalid(format!(
                "open.world_id {:?} is not one of experiment {id}'s worlds ({})",
                open.world_id,
                spec.worlds.join(", ")
            )));
        };
        let experiment = spec.experiment(Vec::new());
        let per_pair = u64::from(spec.runs) * experiment.seed_list().len() as u64;
        if u64::from(open.run_index) >= per_pair {
            return Err(ApiError::invalid(format!(
                "open.run_index {} is past experiment {id}'s runs, 0 to {}",
                open.run_index,
                per_pair - 1
            )));
        }
        let what = format!(
            "run {} of {} in {}",
            open.run_index, open.planner, open.world_id
        );
        match self
            .store
            .episode_slot(id, &open.world_id, &open.planner, open.run_index)
            .await?
        {
            SlotState::Waiting => {}
            SlotState::Taken => {
                return Err(ApiError::new(
                    ErrorKind::Conflict,
                    format!("{what} of experiment {id} is stored already"),
                ))
            }
            SlotState::Missing => {
                return Err(ApiError::internal(format!(
                    "experiment {id} keeps no {what}, which its spec lists"
                )))
            }
        }
        let (seed, index) = experiment.seed_of_run(open.run_index);
        Ok(Resolved {
            world,
            params: spec.params,
            seed,
            index,
            slot: Some((id.to_string(), open.run_index)),
        })
    }

    /// The episode's next step after `command` (none: the first): the next
    /// observation, or the run's end, stored when the episode names an
    /// experiment.
    pub async fn episode_step(
        &self,
        episode: &mut Episode,
        command: Option<EpisodeCommand>,
    ) -> Result<EpisodeStep, ApiError> {
        if let Some(command) = command {
            // The run's thread is waiting for it; if it has ended meanwhile
            // (it never has: it ends only after a command), the end follows.
            let _ = episode.commands.try_send(command);
        }
        if let Some(observation) = episode.observations.recv().await {
            return Ok(EpisodeStep::Observation(observation));
        }
        let run = episode
            .run
            .take()
            .ok_or_else(|| ApiError::invalid("the episode has ended; open a new one"))?;
        let mut record = match run.await {
            Ok(Ok(record)) => record,
            Ok(Err(RunError::Pilot(reason))) => return Err(ApiError::invalid(reason)),
            Ok(Err(e)) => return Err(ApiError::invalid(format!("open: {e}"))),
            Err(e) => return Err(ApiError::internal(format!("the episode's run failed: {e}"))),
        };
        let stored_in = match &episode.slot {
            None => None,
            Some((id, run_index)) => {
                record.run_index = *run_index;
                if !self.store.store_episode(id, &record).await? {
                    return Err(ApiError::new(
                        ErrorKind::Conflict,
                        format!(
                            "run {run_index} of {} in {} of experiment {id} was stored by \
                             another episode meanwhile, or the experiment was cancelled: \
                             this one is not stored",
                            record.planner, record.world
                        ),
                    ));
                }
                tracing::info!(experiment = %id, planner = %record.planner,
                    world = %record.world, run_index, "episode stored");
                Some(id.clone())
            }
        };
        Ok(EpisodeStep::End {
            record: Box::new(record),
            stored_in,
        })
    }
}
