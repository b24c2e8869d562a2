//! pathlab's BARN runs beside a published per-run file (docs/barn.md): the
//! challenge's DWA baseline, DRL-VO, LiCS-KI, or any file of the same form.
//!
//! A line of such a file is `world success collision timeout time score`
//! (the world's index, three 0/1 flags, the time in seconds and a score on its
//! authors' scale, which is ignored: every score here is recomputed from the
//! time and the world's reference path, on the 2 t_opt scale). pathlab's runs
//! map onto the file's three endings: `reached` is success, `collision` is
//! collision, and every other ending (timeout, stuck, no path, missed) is a
//! timeout, as BARN's run script, which waits out the 100 s, would count it.
//!
//! Per world and overall: success, collision and timeout rates, the mean time
//! of successes and the mean score, side by side; Spearman's correlation of
//! per-world success and of per-world mean time with 95% bootstrap intervals
//! over worlds; and the worlds where the two disagree most.

use super::{score, BarnRun, BarnWorld};
use crate::analysis::interval::spearman_ci95;
use crate::analysis::rank::spearman;
use crate::run::Outcome;
use serde::Serialize;

/// One line of a published per-run file.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct PublishedRun {
    /// The world's index (world_N).
    pub world: u32,
    /// Reached the goal.
    pub success: bool,
    /// Collided.
    pub collision: bool,
    /// Timed out.
    pub timeout: bool,
    /// Time of the run (s).
    pub time_s: f64,
}

/// Why a per-run file cannot be read.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("line {line}: {problem}")]
pub struct PublishedError {
    /// 1-based line number.
    pub line: usize,
    /// What is wrong with it.
    pub problem: String,
}

/// Reads a per-run file; blank lines and lines starting with `#` are skipped.
///
/// ```
/// let runs = pathlab_core::barn::compare::read_published("0 1 0 0 7.1 0.5\n12 0 1 0 3.0 0\n").unwrap();
/// assert_eq!((runs[1].world, runs[1].collision, runs[1].time_s), (12, true, 3.0));
/// ```
pub fn read_published(text: &str) -> Result<Vec<PublishedRun>, PublishedError> {
    let mut runs = Vec::new();
    for (k, raw) in text.lines().enumerate() {
        let line = raw.trim();
        if line.is_empty() || line.starts_with('#') {
            continue;
        }
        let bad = |problem: String| PublishedError {
            line: k + 1,
            problem,
        };
        let fields: Vec<&str> = line.split_whitespace().collect();
        if fields.len() < 5 {
            return Err(bad(format!(
                "{} fields; a line is `world success collision timeout time score`",
                fields.len()
            )));
        }
        let world = fields[0]
            .parse::<u32>()
            .map_err(|e| bad(format!("world {:?}: {e}", fields[0])))?;
        let flag = |i: usize, name: &str| -> Result<bool, PublishedError> {
            match fields[i].parse::<f64>() {
                Ok(0.0) => Ok(false),
                Ok(1.0) => Ok(true),
                _ => Err(bad(format!("{name} {:?} is not 0 or 1", fields[i]))),
            }
        };
        let (success, collision, timeout) = (
            flag(1, "success")?,
            flag(2, "collision")?,
            flag(3, "timeout")?,
        );
        let time_s = fields[4]
            .parse::<f64>()
            .ok()
            .filter(|t| t.is_finite() && *t >= 0.0)
            .ok_or_else(|| bad(format!("time {:?} is not a number of seconds", fields[4])))?;
        if u8::from(success) + u8::from(collision) + u8::from(timeout) > 1 {
            return Err(bad(
                "more than one of success, collision, timeout is 1".into()
            ));
        }
        runs.push(PublishedRun {
            world,
            success,
            collision,
            timeout,
            time_s,
        });
    }
    if runs.is_empty() {
        return Err(PublishedError {
            line: 0,
            problem: "no runs in the file".into(),
        });
    }
    Ok(runs)
}

/// The figures of one side (pathlab's or the file's) over some runs.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
#[cfg_attr(feature = "schema", derive(utoipa::ToSchema))]
pub struct Figures {
    /// Runs.
    pub runs: usize,
    /// Fraction that succeeded.
    pub success: f64,
    /// Fraction that collided.
    pub collision: f64,
    /// Fraction that timed out (or ended any other way).
    pub timeout: f64,
    /// Mean time of the successes (s), if any.
    pub mean_time_s: Option<f64>,
    /// Mean score on the 2 t_opt scale.
    pub mean_score: f64,
}

/// One run as the comparison counts it: (success, collision, time, score).
type Counted = (bool, bool, f64, f64);

fn figures(runs: &[Counted]) -> Figures {
    if runs.is_empty() {
        return Figures::default();
    }
    let n = runs.len() as f64;
    let successes: Vec<f64> = runs.iter().filter(|r| r.0).map(|r| r.2).collect();
    let collisions = runs.iter().filter(|r| r.1).count() as f64;
    Figures {
        runs: runs.len(),
        success: successes.len() as f64 / n,
        collision: collisions / n,
        timeout: (n - successes.len() as f64 - collisions) / n,
        mean_time_s: (!successes.is_empty())
            .then(|| successes.iter().sum::<f64>() / successes.len() as f64),
        mean_score: runs.iter().map(|r| r.3).sum::<f64>() / n,
    }
}

/// One world, both sides.
#[derive(Clone, Debug, PartialEq, Serialize)]
#[cfg_attr(feature = "schema", derive(utoipa::ToSchema))]
pub struct WorldComparison {
    /// World name.
    pub world: String,
    /// pathlab's runs there.
    pub pathlab: Figures,
    /// The file's runs there.
    pub published: Figures,
}

/// A rank correlation over worlds, with its bootstrap interval.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
#[cfg_attr(feature = "schema", derive(utoipa::ToSchema))]
pub struct Correlation {
    /// Worlds it is computed over.
    pub worlds: usize,
    /// Spearman's ρ, if defined (neither side constant).
    pub rho: Option<f64>,
    /// 95% percentile bootstrap interval over worlds.
    pub ci95: Option<(f64, f64)>,
}

/// pathlab's planner beside a published file.
#[derive(Clone, Debug, PartialEq, Serialize)]
#[cfg_attr(feature = "schema", derive(utoipa::ToSchema))]
pub struct Comparison {
    /// pathlab's planner.
    pub planner: String,
    /// The published entry (the file's name).
    pub published: String,
    /// Over the worlds both have.
    pub overall: WorldComparison,
    /// Per world, in the benchmark's order.
    pub worlds: Vec<WorldComparison>,
    /// Of per-world success.
    pub success_rank: Correlation,
    /// Of per-world mean time of successes (worlds where both succeeded).
    pub time_rank: Correlation,
    /// The worlds where the two disagree most (success first, then time), at
    /// most five.
    pub disagreements: Vec<String>,
    /// The file's worlds pathlab did not run.
    pub unmatched_worlds: Vec<u32>,
    /// Wilson's 95% interval for the file's success rate over the matched
    /// worlds (as [`super::BarnSummary::success_ci95`] is for pathlab's).
    #[cfg_attr(feature = "schema", schema(value_type = Option<Vec<f64>>))]
    pub published_success_ci95: Option<[f64; 2]>,
    /// The same seeded bootstrap interval for the file's mean score as
    /// pathlab's planners get ([`super::SCORE_CI_SEED`]).
    #[cfg_attr(feature = "schema", schema(value_type = Option<Vec<f64>>))]
    pub published_score_ci95: Option<[f64; 2]>,
}

/// Compares `planner`'s runs (of a BARN report) with `published`, over the
/// worlds both have. `seed` draws the bootstrap.
pub fn compare(
    planner: &str,
    name: &str,
    runs: &[BarnRun],
    worlds: &[BarnWorld],
    published: &[PublishedRun],
    seed: u64,
) -> Comparison {
    let mut rows = Vec::new();
    let (mut all_ours, mut all_theirs) = (Vec::new(), Vec::new());
    for w in worlds {
        let name_of = &w.world.name;
        let Some(index) = name_of
            .strip_prefix("world_")
            .and_then(|i| i.parse::<u32>().ok())
        else {
            continue;
        };
        let t_opt = w.optimal_time();
        let ours: Vec<Counted> = runs
            .iter()
            .filter(|r| r.planner == planner && &r.world == name_of)
            .map(|r| {
                let success = r.outcome == Outcome::Reached;
                (
                    success,
                    r.outcome == Outcome::Collision,
                    r.time_s,
                    score(success, r.time_s, t_opt),
                )
            })
            .collect();
        let theirs: Vec<Counted> = published
            .iter()
            .filter(|p| p.world == index)
            .map(|p| {
                (
                    p.success,
                    p.collision,
                    p.time_s,
                    score(p.success, p.time_s, t_opt),
                )
            })
            .collect();
        if ours.is_empty() || theirs.is_empty() {
            continue;
        }
        rows.push(WorldComparison {
            world: name_of.clone(),
            pathlab: figures(&ours),
            published: figures(&theirs),
        });
        all_ours.extend(ours);
        all_theirs.extend(theirs);
    }
    let matched: Vec<u32> = rows
        .iter()
        .filter_map(|r| r.world.strip_prefix("world_").and_then(|i| i.parse().ok()))
        .collect();
    let mut unmatched: Vec<u32> = published
        .iter()
        .map(|p| p.world)
        .filter(|w| !matched.contains(w))
        .collect();
    unmatched.sort_unstable();
    unmatched.dedup();
    let correlation = |pairs: Vec<(f64, f64)>, seed: u64| {
        let (x, y): (Vec<f64>, Vec<f64>) = pairs.into_iter().unzip();
        Correlation {
            worlds: x.len(),
            rho: spearman(&x, &y),
            ci95: spearman_ci95(&x, &y, seed),
        }
    };
    let success_rank = correlation(
        rows.iter()
            .map(|r| (r.pathlab.success, r.published.success))
            .collect(),
        seed,
    );
    let time_rank = correlation(
        rows.iter()
            .filter_map(|r| Some((r.pathlab.mean_time_s?, r.published.mean_time_s?)))
            .collect(),
        seed.wrapping_add(1),
    );
    let mut order: Vec<&WorldComparison> = rows.iter().collect();
    let gap = |r: &WorldComparison| {
        let time = match (r.pathlab.mean_time_s, r.published.mean_time_s) {
            (Some(a), Some(b)) if b > 0.0 => ((a - b) / b).abs(),
            _ => 1.0,
        };
        ((r.pathlab.success - r.published.success).abs(), time)
    };
    order.sort_by(|a, b| {
        let (ga, gb) = (gap(a), gap(b));
        gb.0.total_cmp(&ga.0).then(gb.1.total_cmp(&ga.1))
    });
    let disagreements = order.iter().take(5).map(|r| r.world.clone()).collect();
    let successes = all_theirs.iter().filter(|r| r.0).count() as u64;
    let published_success_ci95 =
        crate::analysis::interval::wilson(successes, all_theirs.len() as u64)
            .ok()
            .map(|(lo, hi)| [lo, hi]);
    let scores: Vec<f64> = all_theirs.iter().map(|r| r.3).collect();
    let published_score_ci95 = crate::analysis::interval::mean_ci95(&scores, super::SCORE_CI_SEED)
        .ok()
        .map(|(lo, hi)| [lo, hi]);
    Comparison {
        planner: planner.to_string(),
        published: name.to_string(),
        overall: WorldComparison {
            world: "all".into(),
            pathlab: figures(&all_ours),
            published: figures(&all_theirs),
        },
        worlds: rows,
        success_rank,
        time_rank,
        disagreements,
        unmatched_worlds: unmatched,
        published_success_ci95,
        published_score_ci95,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::world::World;

    /// Bad lines are named; scores are recomputed from time, not read; the
    /// published side's figures are those of its lines.
    #[test]
    fn a_file_is_read_and_scored_on_one_scale() {
        let e = read_published("0 1 0 0 7.1 0.5\n0 1 1 0 7.1 0.5\n").unwrap_err();
        assert_eq!(e.line, 2);
        assert!(read_published("0 1 0 0 fast 0.5")
            .unwrap_err()
            .to_string()
            .contains("fast"));
        assert!(read_published("# nothing\n").is_err());
        let text = "0 1 0 0 12.0 99\n0 0 1 0 3.0 99\n0 0 0 1 100 99\n";
        let published = read_published(text).unwrap();
        let world: World = crate::world::builtin("easy").unwrap();
        let mut world = World {
            name: "world_0".into(),
            ..world
        };
        world.reference_path = vec![[0.0, 0.0], [10.0, 0.0]]; // t_opt = 5 s
        let worlds = [BarnWorld::new(world).unwrap()];
        let run = |outcome, time_s| BarnRun {
            world: "world_0".into(),
            planner: "dwa".into(),
            run_index: 0,
            outcome,
            time_s,
            score: 0.0,
            length: None,
            oracle_length: None,
        };
        let ours = [run(Outcome::Reached, 20.0), run(Outcome::Stuck, 60.0)];
        let c = compare("dwa", "dwa.txt", &ours, &worlds, &published, 1);
        let (p, g) = (c.overall.pathlab, c.overall.published);
        assert_eq!(
            (p.runs, p.success, p.collision, p.timeout),
            (2, 0.5, 0.0, 0.5)
        );
        assert_eq!((g.runs, g.mean_time_s), (3, Some(12.0)));
        assert!((g.success - 1.0 / 3.0).abs() < 1e-12 && (g.timeout - 1.0 / 3.0).abs() < 1e-12);
        // 5 / clip(12, 10, 40) = 0.4167 for the one success, 0 for the others.
        assert!(
            (g.mean_score - 5.0 / 12.0 / 3.0).abs() < 1e-12,
            "{}",
            g.mean_score
        );
        assert!((p.mean_score - 0.25 / 2.0).abs() < 1e-12);
        // Wilson's interval for 1 of 3 (binom.wilson in R: 0.0615, 0.7923).
        let [lo, hi] = c.published_success_ci95.unwrap();
        assert!(
            (lo - 0.0615).abs() < 1e-4 && (hi - 0.7923).abs() < 1e-4,
            "{lo} {hi}"
        );
        let [lo, hi] = c.published_score_ci95.unwrap();
        assert!(lo >= 0.0 && lo <= g.mean_score && g.mean_score <= hi && hi <= 5.0 / 12.0 + 1e-12);
        assert_eq!(
            c.success_rank.rho, None,
            "one world has no rank correlation"
        );
    }
}
