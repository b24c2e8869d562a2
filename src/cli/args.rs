//! Arguments that several commands share, and their parsers.

use super::CliError;
use clap::ValueEnum;
use pathlab_core::geometry::Point;
use pathlab_core::import::sdf;
use pathlab_core::profile::RobotProfile;

/// How workers claim (serve and worker).
#[derive(clap::Args, Clone, Debug)]
pub(super) struct QueueArgs {
    /// Seconds a claimed run's lease lasts without renewal; a worker renews its
    /// leases three times per lease, and another worker takes the runs of one
    /// that stopped once their leases expire.
    #[arg(long, default_value_t = 30.0)]
    lease_seconds: f64,
    /// Runs a worker claims at once.
    #[arg(long, default_value_t = 2)]
    claim_batch: u32,
    /// Attempts per run (a panic or a lost lease spends one) before it ends
    /// failed with its last error.
    #[arg(long, default_value_t = 3)]
    max_attempts: u32,
}

impl QueueArgs {
    pub(super) fn policy(&self) -> Result<crate::store::LeasePolicy, CliError> {
        if !(self.lease_seconds.is_finite() && (0.1..=86_400.0).contains(&self.lease_seconds)) {
            return Err(CliError::Usage(
                "--lease-seconds must be a number of seconds from 0.1 to 86400".into(),
            ));
        }
        if !(1..=1000).contains(&self.claim_batch) {
            return Err(CliError::Usage("--claim-batch must be 1 to 1000".into()));
        }
        if !(1..=1000).contains(&self.max_attempts) {
            return Err(CliError::Usage("--max-attempts must be 1 to 1000".into()));
        }
        Ok(crate::store::LeasePolicy {
            ttl: std::time::Duration::from_secs_f64(self.lease_seconds),
            batch: self.claim_batch,
            max_attempts: self.max_attempts,
        })
    }
}

pub(super) fn cores() -> usize {
    std::thread::available_parallelism().map_or(1, |n| n.get())
}

pub(super) fn grace(seconds: f64) -> Result<std::time::Duration, CliError> {
    if !(seconds.is_finite() && (0.0..=86_400.0).contains(&seconds)) {
        return Err(CliError::Usage(
            "--shutdown-grace must be a number of seconds from 0 to 86400".into(),
        ));
    }
    Ok(std::time::Duration::from_secs_f64(seconds))
}

#[derive(Clone, Copy, Debug, ValueEnum)]
pub(super) enum Poses {
    /// The <state> block's poses, where Gazebo last saw the boxes.
    State,
    /// The models' own <pose> elements (what the paper's code read).
    Model,
}

#[derive(Clone, Copy, Debug, ValueEnum)]
pub(super) enum RobotArg {
    /// The TurtleBot3 Burger (docs/robots.md).
    Burger,
    /// The Clearpath Jackal as BARN runs it (docs/barn.md): its UST-10 LiDAR,
    /// the chassis and wheels' 0.458 x 0.416 m outline, skid-steer dynamics, the
    /// EKF's pose, BARN's clock.
    Jackal,
    /// The Jackal as pathlab ran it before (kinematic, the 0.42 x 0.33 m
    /// chassis, the true pose, a 1081-beam LiDAR to 10 m): for earlier figures.
    JackalKinematic,
}

impl From<RobotArg> for RobotProfile {
    fn from(r: RobotArg) -> Self {
        match r {
            RobotArg::Burger => RobotProfile::Burger,
            RobotArg::Jackal => RobotProfile::Jackal,
            RobotArg::JackalKinematic => RobotProfile::JackalKinematic,
        }
    }
}

#[derive(Clone, Copy, Debug, ValueEnum)]
pub(super) enum PresetArg {
    /// The BARN benchmark: start (-2.25, 3), goal (-2.25, 13), x -4.5..0, y 0..14.
    Barn,
}

#[derive(Clone, Copy, Debug, ValueEnum)]
pub(super) enum LogFormat {
    /// Human-readable lines.
    Text,
    /// One JSON object per event.
    Json,
}

impl From<Poses> for sdf::PoseSource {
    fn from(p: Poses) -> Self {
        match p {
            Poses::State => sdf::PoseSource::State,
            Poses::Model => sdf::PoseSource::Model,
        }
    }
}

impl From<PresetArg> for sdf::Preset {
    fn from(p: PresetArg) -> Self {
        match p {
            PresetArg::Barn => sdf::Preset::Barn,
        }
    }
}

/// The seeds of `--seeds` (one value to clap, not many).
#[derive(Clone, Debug)]
pub struct SeedList(pub(super) Vec<u64>);

/// `--seeds`: "A..B" (inclusive, at most [`pathlab_core::experiment::MAX_SEEDS`]) or
/// "a,b,c".
pub(super) fn parse_seeds(s: &str) -> Result<SeedList, String> {
    let number = |t: &str| {
        t.trim()
            .parse::<u64>()
            .map_err(|e| format!("{t:?} is not a seed (an integer from 0 to 2^64 - 1): {e}"))
    };
    let seeds: Vec<u64> = if let Some((a, b)) = s.split_once("..") {
        let (a, b) = (number(a)?, number(b)?);
        if a > b {
            return Err(format!("{s:?}: the range is empty ({a} > {b})"));
        }
        if b - a >= pathlab_core::experiment::MAX_SEEDS as u64 {
            return Err(format!(
                "{s:?}: {} seeds; the most is {}",
                u128::from(b - a) + 1,
                pathlab_core::experiment::MAX_SEEDS
            ));
        }
        (a..=b).collect()
    } else {
        s.split(',').map(number).collect::<Result<_, _>>()?
    };
    pathlab_core::experiment::check_seeds(&seeds).map_err(|e| e.to_string())?;
    Ok(SeedList(seeds))
}

pub(super) fn parse_point(s: &str) -> Result<Point, String> {
    let parts: Vec<&str> = s.split(',').collect();
    match parts.as_slice() {
        [x, y] => match (x.trim().parse::<f64>(), y.trim().parse::<f64>()) {
            (Ok(x), Ok(y)) if x.is_finite() && y.is_finite() => Ok([x, y]),
            _ => Err(format!("{s:?} is not two finite numbers")),
        },
        _ => Err(format!("{s:?} must be \"x,y\"")),
    }
}

/// `--params` and `--robot`, as run, reproduce and benchmark take them.
#[derive(clap::Args, Debug)]
pub(super) struct ParamArgs {
    /// Parameter overrides as JSON, e.g. '{"sim": {"safety_margin": 0.2}, "planner":
    /// {"population": 30}}' (names as in core/src/sim/mod.rs and core/src/planners/mod.rs).
    #[arg(long)]
    pub(super) params: Option<String>,
    /// The robot whose figures the parameters start from (docs/robots.md, docs/barn.md); --params
    /// then overrides them field by field.
    #[arg(long, value_enum, default_value = "burger")]
    pub(super) robot: RobotArg,
}

impl ParamArgs {
    pub(super) fn resolve(&self) -> Result<pathlab_core::run::Params, CliError> {
        parse_params(self.params.as_deref(), self.robot)
    }
}

fn parse_params(
    text: Option<&str>,
    robot: RobotArg,
) -> Result<pathlab_core::run::Params, CliError> {
    let profile = RobotProfile::from(robot);
    let params = match text {
        Some(t) => {
            let overrides: serde_json::Value =
                serde_json::from_str(t).map_err(|e| CliError::Usage(format!("--params: {e}")))?;
            profile
                .params_with(&overrides)
                .map_err(|e| CliError::Usage(format!("--params: {e}")))?
        }
        None => profile.params(),
    };
    params
        .validate()
        .map_err(|e| CliError::Usage(format!("--params: {e}")))?;
    Ok(params)
}

/// A bare port ("8080", "0") listens on loopback.
pub(super) fn listen_address(a: &str) -> String {
    if a.parse::<u16>().is_ok() {
        format!("127.0.0.1:{a}")
    } else {
        a.to_string()
    }
}

/// Structured logs on stderr: `RUST_LOG` filters (default `info`).
pub(super) fn init_logging(format: LogFormat) {
    use std::io::IsTerminal;
    let filter = tracing_subscriber::EnvFilter::try_from_default_env()
        .unwrap_or_else(|_| tracing_subscriber::EnvFilter::new("info"));
    let builder = tracing_subscriber::fmt()
        .with_env_filter(filter)
        .with_writer(std::io::stderr);
    let _ = match format {
        LogFormat::Json => builder.json().try_init(),
        LogFormat::Text => builder
            .with_ansi(std::io::stderr().is_terminal())
            .try_init(),
    };
}
