//! PSOD (paper, Algorithm 2): D* Lite drives the robot toward the goal, repairing
//! its plan incrementally as the map changes; PSO then moves a few randomly chosen
//! via points of that plan, the path through them re-interpolated by a cubic spline
//! (centripetal Catmull–Rom, which passes through every knot without cusps or
//! overshoot), and the shortest collision-free result is kept. The next turning
//! point is the farthest visible point along it.
//!
//! The knots are the D* Lite path after line-of-sight shortening (its corners);
//! candidates are the shortened polyline itself, its spline, and every spline PSO
//! visits, so PSO can only improve on the plain plan.

use super::psofs::swarm;
use super::{
    next_turning_point, shorten, Decision, IncrementalSearch, PlanContext, Planner, PlannerConfig,
};
use crate::geometry::{dist, polyline_length, Point};
use crate::sim::map::KnownMap;
use crate::world::World;
use rand::seq::index::sample;
use rand::Rng;

pub(super) struct Psod {
    cfg: PlannerConfig,
    incremental: IncrementalSearch,
}

pub(super) fn new(_: &World, cfg: &PlannerConfig) -> Result<Box<dyn Planner>, super::CreateError> {
    Ok(Box::new(Psod {
        cfg: cfg.clone(),
        incremental: IncrementalSearch::default(),
    }))
}

/// Samples a centripetal Catmull–Rom spline through `knots`, `per_span` points per
/// span, knots included.
pub fn catmull_rom(knots: &[Point], per_span: usize) -> Vec<Point> {
    if knots.len() < 3 {
        return knots.to_vec();
    }
    let n = knots.len();
    let at = |i: isize| knots[i.clamp(0, n as isize - 1) as usize];
    let mut out = vec![knots[0]];
    for i in 0..n - 1 {
        let p = [
            at(i as isize - 1),
            at(i as isize),
            at(i as isize + 1),
            at(i as isize + 2),
        ];
        // Knot spacing sqrt(chord length), with a floor so that repeated end knots
        // do not divide by zero.
        let mut t = [0.0f64; 4];
        for k in 1..4 {
            t[k] = t[k - 1] + dist(p[k - 1], p[k]).sqrt().max(1e-6);
        }
        let lerp = |a: Point, b: Point, ta: f64, tb: f64, u: f64| {
            let w = (u - ta) / (tb - ta);
            [a[0] + (b[0] - a[0]) * w, a[1] + (b[1] - a[1]) * w]
        };
        for s in 1..=per_span {
            let u = t[1] + (t[2] - t[1]) * s as f64 / per_span as f64;
            let a1 = lerp(p[0], p[1], t[0], t[1], u);
            let a2 = lerp(p[1], p[2], t[1], t[2], u);
            let a3 = lerp(p[2], p[3], t[2], t[3], u);
            let b1 = lerp(a1, a2, t[0], t[2], u);
            let b2 = lerp(a2, a3, t[1], t[3], u);
            out.push(lerp(b1, b2, t[1], t[2], u));
        }
    }
    out
}

fn clear_polyline(map: &KnownMap, p: &[Point]) -> bool {
    p.windows(2).all(|w| map.segment_clear(w[0], w[1]))
}

impl Psod {
    /// PSO over the via points' positions; returns the best collision-free path.
    fn optimise(&self, ctx: &mut PlanContext, knots: Vec<Point>) -> Vec<Point> {
        let map = ctx.map;
        let per_span = self.cfg.spline_samples;
        // Length of the spline through `k` if it is collision-free, exact when below
        // `bound`; at or above `bound` the collision check is skipped, since such a
        // candidate can beat neither its particle's best nor the overall best.
        let score = |k: &[Point], bound: f64| {
            let s = catmull_rom(k, per_span);
            let len = polyline_length(&s);
            if len >= bound || clear_polyline(map, &s) {
                (len, s)
            } else {
                (f64::INFINITY, s)
            }
        };
        let mut best = (polyline_length(&knots), knots.clone());
        let (len, s) = score(&knots, f64::INFINITY);
        if len < best.0 {
            best = (len, s);
        }
        let interior = knots.len().saturating_sub(2);
        if interior == 0 {
            return best.1;
        }
        let m = self.cfg.via_points.min(interior);
        let mut via: Vec<usize> = sample(ctx.rng, interior, m)
            .into_iter()
            .map(|i| i + 1)
            .collect();
        via.sort_unstable();
        let sw = swarm(&self.cfg);
        let spread = self.cfg.via_spread;
        let place = |offsets: &[Point]| {
            let mut k = knots.clone();
            for (j, &i) in via.iter().enumerate() {
                k[i] = [k[i][0] + offsets[j][0], k[i][1] + offsets[j][1]];
            }
            k
        };
        // Each particle is the set of offsets of the via points from their knots.
        let rng = &mut *ctx.rng;
        let mut x: Vec<Vec<Point>> = (0..sw.population)
            .map(|p| {
                (0..m)
                    .map(|_| {
                        if p == 0 {
                            [0.0, 0.0]
                        } else {
                            [
                                rng.random_range(-spread..=spread),
                                rng.random_range(-spread..=spread),
                            ]
                        }
                    })
                    .collect()
            })
            .collect();
        let mut v = vec![vec![[0.0, 0.0]; m]; sw.population];
        let mut pbest = x.clone();
        let mut pfit: Vec<f64> = Vec::with_capacity(sw.population);
        for xi in &x {
            let (f, s) = score(&place(xi), f64::INFINITY);
            if f < best.0 {
                best = (f, s);
            }
            pfit.push(f);
        }
        let gi = (0..sw.population)
            .min_by(|a, b| pfit[*a].total_cmp(&pfit[*b]))
            .expect("population >= 1");
        let (mut gbest, mut gfit) = (pbest[gi].clone(), pfit[gi]);
        for _ in 0..sw.iterations {
            for i in 0..sw.population {
                for j in 0..m {
                    for k in 0..2 {
                        let (r1, r2): (f64, f64) = (rng.random(), rng.random());
                        v[i][j][k] = sw.w * v[i][j][k]
                            + sw.c1 * r1 * (pbest[i][j][k] - x[i][j][k])
                            + sw.c2 * r2 * (gbest[j][k] - x[i][j][k]);
                        v[i][j][k] = v[i][j][k].clamp(-2.0 * spread, 2.0 * spread);
                        x[i][j][k] = (x[i][j][k] + v[i][j][k]).clamp(-4.0 * spread, 4.0 * spread);
                    }
                }
                let (f, s) = score(&place(&x[i]), pfit[i]);
                if f < pfit[i] {
                    pfit[i] = f;
                    pbest[i] = x[i].clone();
                    if f < gfit {
                        gfit = f;
                        gbest = x[i].clone();
                    }
                }
                if f < best.0 {
                    best = (f, s);
                }
            }
            ctx.stats.pso_iterations += 1;
        }
        best.1
    }
}

impl Planner for Psod {
    fn decide(&mut self, ctx: &mut PlanContext) -> Decision {
        ctx.stats.decisions += 1;
        let here = ctx.robot.position();
        let Some(mut path) = self.incremental.path(ctx) else {
            return Decision::NoPath;
        };
        path.insert(0, here);
        let knots = shorten(ctx.map, &path);
        let best = self.optimise(ctx, knots);
        match next_turning_point(ctx.map, here, &best[1..], 2.0 * ctx.sim.waypoint_tolerance) {
            Some(p) => Decision::Waypoint(p),
            None => Decision::NoPath,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn spline_passes_through_knots() {
        let k = [[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [2.0, 1.0]];
        let s = catmull_rom(&k, 5);
        assert_eq!(s.len(), 16);
        for (i, knot) in k.iter().enumerate() {
            let p = s[i * 5];
            assert!(dist(p, *knot) < 1e-9, "{p:?} vs {knot:?}");
        }
    }
}
