//! Simulation episodes, the simulation stream's operations: a planner pathlab
//! does not run (the client's) drives pathlab's simulated robot through a
//! world. The run is the run loop's own, stepped by the stream's task one
//! command at a time ([`pathlab_core::run::Stepped`], the loop of
//! [`pathlab_core::run::execute_with`]) and held to the rules of pathlab's
//! own planners ([`pathlab_core::run::Held`]: the referee and the robot's
//! limits). A step is the simulator's few tens of microseconds, done in the
//! task: a thread of its own would cost two thread hand-overs a step, more
//! than the step. Episodes are admitted under `--max-episodes`; one that
//! names an experiment fills the run the experiment keeps for it, and only a
//! finished run is stored.

use super::{ApiError, ErrorKind, Service, WorldRef};
use crate::store::SlotState;
use pathlab_core::drive::{Answer, LaserScan};
use pathlab_core::planners::PlannerStats;
use pathlab_core::profile::RobotProfile;
use pathlab_core::run::{oracle_length, Held, Params, RunError, RunIds, RunRecord, Stepped};
use pathlab_core::sim::robot::Robot;
use pathlab_core::world::World;
use std::borrow::Cow;
use std::time::{Duration, Instant};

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

/// An open episode: its run, the rules its planner is held to, and its place.
pub struct Episode {
    /// The run, until it ends (boxed: an episode moves between a stream's
    /// lanes and their tasks).
    run: Option<Box<Stepped<'static>>>,
    held: Box<Held>,
    /// When the question the client is answering was asked (`None`: none is).
    asked: Option<Instant>,
    /// The experiment, and the run index in it.
    slot: Option<(String, u32)>,
    _permit: EpisodePermit,
}

/// Whose world an oracle length is of: an experiment's (its id) or a stored
/// or built-in one (`None`), the world's name, and the oracle's clearance
/// (its bits). Worlds are immutable under their names, and an experiment's
/// are fixed with it, so the key names the length for good.
pub(crate) type OracleKey = (Option<String>, String, u64);

/// What an episode's open would otherwise find anew each time (a vectorised
/// environment opens the same worlds over and over): the oracle length, a
/// millisecond's search, and the stored world, a store query and its JSON.
/// Both stay true: worlds are immutable under their names.
#[derive(Clone)]
pub(crate) struct EpisodeCache {
    oracles: std::sync::Arc<quick_cache::sync::Cache<OracleKey, Option<f64>>>,
    worlds: std::sync::Arc<quick_cache::sync::Cache<String, std::sync::Arc<World>>>,
}

impl Default for EpisodeCache {
    fn default() -> Self {
        EpisodeCache {
            oracles: std::sync::Arc::new(quick_cache::sync::Cache::new(1024)),
            worlds: std::sync::Arc::new(quick_cache::sync::Cache::new(256)),
        }
    }
}

impl std::fmt::Debug for EpisodeCache {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("EpisodeCache")
            .field("oracles", &self.oracles.len())
            .field("worlds", &self.worlds.len())
            .finish()
    }
}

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
                let world = match self.episode_cache.worlds.get(&open.world_id) {
                    Some(world) => World::clone(&world),
                    None => {
                        let world = self.resolve(WorldRef::Id(open.world_id.clone())).await?;
                        let cached = std::sync::Arc::new(world.clone());
                        self.episode_cache
                            .worlds
                            .insert(open.world_id.clone(), cached);
                        world
                    }
                };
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
        let (world, params, planner) = (r.world, r.params, open.planner);
        let steers = !open.waypoints;
        // The world's oracle length, as `pathlab run` records it: a search of
        // the whole world, off the runtime's threads, once a world.
        let key = (
            open.experiment_id.clone(),
            world.name.clone(),
            params.planner.oracle_clearance.to_bits(),
        );
        let oracle = match self.episode_cache.oracles.get(&key) {
            Some(oracle) => oracle,
            None => {
                let (world, params) = (world.clone(), params.planner.clone());
                let oracle = tokio::task::spawn_blocking(move || oracle_length(&world, &params))
                    .await
                    .map_err(|e| ApiError::internal(format!("the episode's oracle failed: {e}")))?;
                self.episode_cache.oracles.insert(key, oracle);
                oracle
            }
        };
        let held = Box::new(Held::new(&world, &params, steers));
        let ids = RunIds {
            planner,
            seed: r.seed,
            run_index: r.index,
            oracle,
        };
        let run = Stepped::start(Cow::Owned(world), Cow::Owned(params), ids, steers)
            .map_err(|e| ApiError::invalid(format!("open: {e}")))?;
        Ok((
            Episode {
                run: Some(Box::new(run)),
                held,
                asked: None,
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
        let run = episode
            .run
            .as_mut()
            .ok_or_else(|| ApiError::invalid("the episode has ended; open a new one"))?;
        if let (Some(command), Some(asked)) = (command, episode.asked.take()) {
            let answer = match episode.held.hold((command.answer, command.stats)) {
                Ok(answer) => answer,
                Err(e) => {
                    episode.run = None;
                    return Err(ApiError::invalid(match e {
                        RunError::Pilot(reason) => reason,
                        e => e.to_string(),
                    }));
                }
            };
            run.answer(answer, asked.elapsed());
        }
        while let Some(asked) = run.observe() {
            // The referee's end comes before the planner is asked.
            if let Some(end) = episode.held.judge(&asked.obs, asked.truth) {
                run.answer(end, Duration::ZERO);
                continue;
            }
            let sim = &run.params().sim;
            let scans = asked
                .obs
                .scans
                .iter()
                .zip(&asked.taken_at)
                .map(|(scan, at)| LaserScan::of(scan, sim, at))
                .collect();
            episode.asked = Some(Instant::now());
            return Ok(EpisodeStep::Observation(EpisodeObservation {
                t: asked.obs.t,
                robot: asked.obs.robot,
                scans,
            }));
        }
        let run = episode.run.take().expect("checked above");
        let stats = episode.held.stats();
        // The record's metrics (clearances along the path and trajectory)
        // are the run's heaviest part: off the runtime's threads.
        let mut record = tokio::task::spawn_blocking(move || run.finish(stats))
            .await
            .map_err(|e| ApiError::internal(format!("the episode's record failed: {e}")))?;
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
