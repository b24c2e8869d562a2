//! The PSO step shared by the hybrids (docs/planners.md).
//!
//! Particles are candidate turning points in the disc of sensor range around the
//! robot. Fitness is the distance from the point to the goal; a point whose straight
//! segment from the robot is blocked in the known inflated map is infeasible
//! (infinite fitness). The standard update is
//! `v = w v + c1 r1 (pbest - x) + c2 r2 (gbest - x)`, `x = x + v`, with positions
//! kept inside the disc.
//!
//! [`Update::Diversity`] is the attractive-repulsive variant PSOA uses (paper,
//! Algorithm 1): with swarm diversity above `high` the standard update; between
//! `low` and `high` attraction to the particle's own best and repulsion from the
//! global best; below `low` repulsion from both (and the inertia reversed).
//! Diversity is the mean distance of the particles from their centroid divided by
//! the search disc's diameter (Riget and Vesterstrøm's normalisation).

use super::PlanContext;
use crate::geometry::{dist, Point};
use rand::Rng;

/// How particles move.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Update {
    /// The standard global-best update.
    Standard,
    /// Attractive-repulsive PSO switched on diversity.
    Diversity {
        /// Below this: repulsion.
        low: f64,
        /// Above this: attraction.
        high: f64,
    },
}

/// What a particle's position is scored by (lower is better; blocked is infinite).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Fitness {
    /// The paper's: distance from the point to the goal.
    DistanceToGoal,
    /// `psofs+`: the length of the two-segment path robot → point → goal, plus the
    /// search radius when the point's segment on to the goal crosses a known
    /// obstacle; ties (points on the straight line to the goal) go to the farther
    /// point. Unlike the paper's score this counts the cost of getting to the point,
    /// so the best point is the corner a taut path would turn at.
    ViaPoint,
}

/// PSO coefficients.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Swarm {
    /// Particles.
    pub population: usize,
    /// Iterations.
    pub iterations: usize,
    /// Inertia weight.
    pub w: f64,
    /// Cognitive coefficient.
    pub c1: f64,
    /// Social coefficient.
    pub c2: f64,
}

/// A uniformly random point in the disc of `radius` around `c`.
pub fn random_in_disc(rng: &mut impl Rng, c: Point, radius: f64) -> Point {
    let r = radius * rng.random::<f64>().sqrt();
    let a = std::f64::consts::TAU * rng.random::<f64>();
    [c[0] + r * a.cos(), c[1] + r * a.sin()]
}

fn clamp_to_disc(p: Point, c: Point, radius: f64) -> Point {
    let d = dist(p, c);
    if d <= radius {
        p
    } else {
        let k = radius / d;
        [c[0] + (p[0] - c[0]) * k, c[1] + (p[1] - c[1]) * k]
    }
}

/// Mean distance from the centroid over the disc's diameter.
fn diversity(xs: &[Point], radius: f64) -> f64 {
    let n = xs.len() as f64;
    let cx = xs.iter().map(|p| p[0]).sum::<f64>() / n;
    let cy = xs.iter().map(|p| p[1]).sum::<f64>() / n;
    xs.iter().map(|p| dist(*p, [cx, cy])).sum::<f64>() / (n * 2.0 * radius)
}

/// Runs the PSO step and returns the best feasible turning point, if any point
/// found gets closer to the goal than the robot is. When the goal itself is within
/// the disc and visible it is returned at once: it is the fitness optimum.
pub fn turning_point(
    ctx: &mut PlanContext,
    swarm: &Swarm,
    radius: f64,
    update: Update,
    score: Fitness,
) -> Option<Point> {
    let here = ctx.robot.position();
    let goal = ctx.goal;
    if dist(here, goal) <= radius && ctx.map.segment_clear(here, goal) {
        return Some(goal);
    }
    let map = ctx.map;
    // Fitness of a point, exact when it is below `bound`; otherwise some value at
    // or above `bound`. The swarm only ever asks whether a point beats its own best
    // (and the global best is never worse than that), so the line-of-sight checks,
    // the expensive part, are skipped for points that cannot win: the result is the
    // same as always computing them.
    let fitness = |p: Point, bound: f64| {
        let lower = match score {
            Fitness::DistanceToGoal => dist(p, goal),
            Fitness::ViaPoint => {
                let step = dist(here, p);
                step + dist(p, goal) - 1e-3 * step
            }
        };
        if lower >= bound {
            return lower;
        }
        if !map.segment_clear(here, p) {
            return f64::INFINITY;
        }
        match score {
            Fitness::DistanceToGoal => lower,
            Fitness::ViaPoint if map.segment_clear(p, goal) => lower,
            Fitness::ViaPoint => lower + radius,
        }
    };
    let rng = &mut *ctx.rng;
    let mut x: Vec<Point> = (0..swarm.population)
        .map(|_| random_in_disc(rng, here, radius))
        .collect();
    let mut v = vec![[0.0, 0.0]; swarm.population];
    let mut pbest = x.clone();
    let mut pfit: Vec<f64> = x.iter().map(|p| fitness(*p, f64::INFINITY)).collect();
    let mut g = 0;
    for i in 1..swarm.population {
        if pfit[i] < pfit[g] {
            g = i;
        }
    }
    let (mut gbest, mut gfit) = (pbest[g], pfit[g]);
    for _ in 0..swarm.iterations {
        let (sign_w, sign_p, sign_g) = match update {
            Update::Standard => (1.0, 1.0, 1.0),
            Update::Diversity { low, high } => {
                let div = diversity(&x, radius);
                if div > high {
                    (1.0, 1.0, 1.0)
                } else if div >= low {
                    (1.0, 1.0, -1.0)
                } else {
                    (-1.0, -1.0, -1.0)
                }
            }
        };
        for i in 0..swarm.population {
            for k in 0..2 {
                let (r1, r2): (f64, f64) = (rng.random(), rng.random());
                v[i][k] = sign_w * swarm.w * v[i][k]
                    + sign_p * swarm.c1 * r1 * (pbest[i][k] - x[i][k])
                    + sign_g * swarm.c2 * r2 * (gbest[k] - x[i][k]);
                // No step longer than the disc's diameter.
                v[i][k] = v[i][k].clamp(-2.0 * radius, 2.0 * radius);
                x[i][k] += v[i][k];
            }
            x[i] = clamp_to_disc(x[i], here, radius);
            let f = fitness(x[i], pfit[i]);
            if f < pfit[i] {
                pfit[i] = f;
                pbest[i] = x[i];
                if f < gfit {
                    gfit = f;
                    gbest = x[i];
                }
            }
        }
        ctx.stats.pso_iterations += 1;
    }
    // A point that does not bring the robot closer is no progress.
    (gfit.is_finite() && dist(gbest, goal) < dist(here, goal) - 0.05).then_some(gbest)
}
