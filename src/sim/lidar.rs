//! The LiDAR: beams ray-cast against the true world (boxes and bounds), with
//! Gaussian range noise.

use super::SimConfig;
use crate::geometry::{dist, OrientedBox, Point};
use crate::seed::RunRng;
use crate::world::World;
use rand_distr::{Distribution, Normal};
use std::f64::consts::TAU;

/// One scan: the sensor pose and each beam's range (`None`: no return within range).
#[derive(Clone, Debug, PartialEq)]
pub struct Scan {
    /// Sensor position.
    pub origin: Point,
    /// Sensor heading (rad); beam `i` points at `heading + i * 2π / n`.
    pub heading: f64,
    /// Ranges (m); `None` for no return within `range_max` or a return closer than
    /// `range_min` (which the LDS-01 reports as invalid).
    pub ranges: Vec<Option<f64>>,
}

impl Scan {
    /// Direction of beam `i` (unit vector).
    pub fn direction(&self, i: usize) -> Point {
        let a = self.heading + TAU * i as f64 / self.ranges.len() as f64;
        [a.cos(), a.sin()]
    }
}

/// Distance from `origin` along unit `dir` to the inside of the bounds.
fn bounds_distance(world: &World, origin: Point, dir: Point) -> f64 {
    let b = &world.bounds;
    let mut t = f64::INFINITY;
    for a in 0..2 {
        if dir[a] > 1e-15 {
            t = t.min((b.max[a] - origin[a]) / dir[a]);
        } else if dir[a] < -1e-15 {
            t = t.min((b.min[a] - origin[a]) / dir[a]);
        }
    }
    t.max(0.0)
}

/// Casts one scan from `origin` at `heading`. Only boxes that could be within range
/// are tested.
pub fn scan(world: &World, origin: Point, heading: f64, cfg: &SimConfig, rng: &mut RunRng) -> Scan {
    let near: Vec<&OrientedBox> = world
        .boxes()
        .filter(|b| dist(origin, b.center) - b.circumradius() < cfg.range_max)
        .collect();
    let noise = Normal::new(0.0, cfg.range_noise_sd).expect("validated: sd is finite and >= 0");
    let mut ranges = Vec::with_capacity(cfg.beams);
    for i in 0..cfg.beams {
        let a = heading + TAU * i as f64 / cfg.beams as f64;
        let dir = [a.cos(), a.sin()];
        let mut t = bounds_distance(world, origin, dir);
        for b in &near {
            if let Some(d) = b.ray_distance(origin, dir) {
                t = t.min(d);
            }
        }
        // Noise is drawn for every beam, hit or not, so that the stream of draws
        // does not depend on what the beams hit.
        let measured = t + noise.sample(rng);
        ranges.push(
            (t <= cfg.range_max && measured >= cfg.range_min).then(|| measured.min(cfg.range_max)),
        );
    }
    Scan {
        origin,
        heading,
        ranges,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::seed::run_rng;

    #[test]
    fn ranges_match_the_geometry() {
        let world = crate::world::builtin("easy").unwrap();
        let cfg = SimConfig {
            range_noise_sd: 0.0,
            ..SimConfig::default()
        };
        let mut rng = run_rng(1, "easy", "test", 0);
        // From the start (-4.5, -4.5) facing +x: the wall ring's inner face at
        // y = -5 is 0.5 m straight down (beam 270).
        let s = scan(&world, [-4.5, -4.5], 0.0, &cfg, &mut rng);
        let down = s.ranges[270].unwrap();
        assert!((down - 0.5).abs() < 0.01, "{down}");
        // Straight ahead along y = -4.5 nothing is within 3.5 m (the wall is 9.5 m away).
        assert_eq!(s.ranges[0], None);
        // With noise, the mean error over many beams stays small.
        let noisy = scan(&world, [-4.5, -4.5], 0.0, &SimConfig::default(), &mut rng);
        let hits: Vec<(f64, f64)> = s
            .ranges
            .iter()
            .zip(&noisy.ranges)
            .filter_map(|(a, b)| Some(((*a)?, (*b)?)))
            .collect();
        assert!(hits.len() > 50);
        let mean_err: f64 = hits.iter().map(|(a, b)| b - a).sum::<f64>() / hits.len() as f64;
        assert!(mean_err.abs() < 0.005, "{mean_err}");
    }
}
