//! The LiDAR: beams ray-cast against the true world (boxes and bounds), with
//! Gaussian range noise.
//!
//! Speed matters here (a run takes about 300 scans of 360 beams), so a [`Lidar`]
//! is built once per run: it keeps each box's rotation and the beams' unit vectors,
//! and a scan visits each nearby box only for the beams inside the angular sector
//! the box covers, instead of testing every beam against every box.

use super::SimConfig;
use crate::geometry::{dist, Point, Shape};
use crate::seed::RunRng;
use crate::world::{Bounds, World};
use rand_distr::{Distribution, Normal};
use std::f64::consts::{PI, TAU};

/// One scan: the sensor pose and each beam's range (`None`: no return within range).
#[derive(Clone, Debug, PartialEq)]
pub struct Scan {
    /// Sensor position.
    pub origin: Point,
    /// Sensor heading (rad); beam `i` points at `heading + i * 2π / n`.
    pub heading: f64,
    /// Unit vector of each beam.
    pub directions: Vec<Point>,
    /// Ranges (m); `None` for no return within `range_max`, and `Some(0.0)` for a
    /// return closer than `range_min`, which the LDS-01 reports as 0 (invalid).
    pub ranges: Vec<Option<f64>>,
}

impl Scan {
    /// The same ranges as if taken from `origin` at `heading`: where a robot
    /// whose odometry is wrong places the scan it took elsewhere.
    pub fn seen_from(mut self, origin: Point, heading: f64) -> Scan {
        let (s, c) = (heading - self.heading).sin_cos();
        for d in &mut self.directions {
            *d = [c * d[0] - s * d[1], s * d[0] + c * d[1]];
        }
        self.origin = origin;
        self.heading = heading;
        self
    }
}

/// A shape with a box's rotation precomputed.
#[derive(Clone, Copy, Debug)]
struct Frame {
    shape: Shape,
    cos: f64,
    sin: f64,
}

impl Frame {
    fn new(shape: Shape) -> Frame {
        let yaw = match shape {
            Shape::Box(b) => b.yaw,
            Shape::Circle(_) => 0.0,
        };
        let (sin, cos) = yaw.sin_cos();
        Frame { shape, cos, sin }
    }

    #[inline]
    fn ray(&self, origin: Point, dir: Point) -> Option<f64> {
        match &self.shape {
            Shape::Box(b) => b.ray_distance_rotated(self.cos, self.sin, origin, dir),
            Shape::Circle(c) => c.ray_distance(origin, dir),
        }
    }

    /// The beam angles, relative to the direction from `origin` to the centre,
    /// that can meet the shape (`origin` outside it).
    fn sector(&self, origin: Point, base: f64) -> (f64, f64) {
        match &self.shape {
            Shape::Box(b) => {
                let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
                for c in b.corners() {
                    let a = (c[1] - origin[1]).atan2(c[0] - origin[0]) - base;
                    let a = (a + PI).rem_euclid(TAU) - PI;
                    lo = lo.min(a);
                    hi = hi.max(a);
                }
                (lo, hi)
            }
            Shape::Circle(c) => {
                let half = (c.radius / dist(origin, c.center)).min(1.0).asin();
                (-half, half)
            }
        }
    }
}

/// A LiDAR mounted at the robot's centre, in one world.
#[derive(Clone, Debug)]
pub struct Lidar {
    frames: Vec<Frame>,
    bounds: Bounds,
    /// (cos, sin) of each beam's angle relative to the heading.
    beams: Vec<(f64, f64)>,
    range_min: f64,
    range_max: f64,
    noise: Normal<f64>,
}

/// Distance from `origin` along unit `dir` to the inside of the bounds.
fn bounds_distance(b: &Bounds, origin: Point, dir: Point) -> f64 {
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

impl Lidar {
    /// A LiDAR with `cfg`'s beams, range and noise, sensing `world`.
    pub fn new(world: &World, cfg: &SimConfig) -> Lidar {
        let n = cfg.beams;
        Lidar {
            frames: world.shapes().map(|b| Frame::new(*b)).collect(),
            bounds: world.bounds,
            beams: (0..n)
                .map(|i| (TAU * i as f64 / n as f64).sin_cos())
                .map(|(s, c)| (c, s))
                .collect(),
            range_min: cfg.range_min,
            range_max: cfg.range_max,
            noise: Normal::new(0.0, cfg.range_noise_sd).expect("validated: sd is finite and >= 0"),
        }
    }

    /// Casts one scan from `origin` at `heading`; noise is drawn from `rng`, one
    /// draw per beam in beam order whatever the beams hit.
    pub fn scan(&self, origin: Point, heading: f64, rng: &mut RunRng) -> Scan {
        let n = self.beams.len();
        let (hs, hc) = heading.sin_cos();
        let directions: Vec<Point> = self
            .beams
            .iter()
            .map(|&(c, s)| [hc * c - hs * s, hs * c + hc * s])
            .collect();
        let mut t: Vec<f64> = directions
            .iter()
            .map(|d| bounds_distance(&self.bounds, origin, *d))
            .collect();
        let step = TAU / n as f64;
        for f in &self.frames {
            let b = &f.shape;
            let center = b.center();
            if dist(origin, center) - b.circumradius() >= self.range_max {
                continue;
            }
            if b.signed_distance_to_point(origin) <= 0.0 {
                // Inside a box (only after a collision): every beam sees it at 0.
                t.iter_mut().for_each(|v| *v = 0.0);
                continue;
            }
            // The sector of beam angles the shape can cover.
            let base = (center[1] - origin[1]).atan2(center[0] - origin[0]);
            let (lo, hi) = f.sector(origin, base);
            let first = ((base + lo - heading) / step).floor() as i64;
            let last = ((base + hi - heading) / step).ceil() as i64;
            for k in first..=last.min(first + n as i64 - 1) {
                let i = k.rem_euclid(n as i64) as usize;
                if let Some(d) = f.ray(origin, directions[i]) {
                    if d < t[i] {
                        t[i] = d;
                    }
                }
            }
        }
        let ranges = t
            .iter()
            .map(|&true_range| {
                // One draw per beam whatever it returns, so that the noise of
                // the next beams does not depend on this one.
                let measured = true_range + self.noise.sample(rng);
                if true_range > self.range_max {
                    None
                } else if measured < self.range_min {
                    // Too close to measure: the LDS-01 reports 0, invalid; the
                    // map learns nothing from the beam (it is not "no return",
                    // which would clear the cells behind the obstacle).
                    Some(0.0)
                } else {
                    Some(measured.min(self.range_max))
                }
            })
            .collect();
        Scan {
            origin,
            heading,
            directions,
            ranges,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::seed::run_rng;

    /// Every beam against every box, the slow obvious way.
    fn brute_force(world: &World, origin: Point, dir: Point) -> f64 {
        let mut t = bounds_distance(&world.bounds, origin, dir);
        for b in world.shapes() {
            if let Some(d) = b.ray_distance(origin, dir) {
                t = t.min(d);
            }
        }
        t
    }

    #[test]
    fn sector_casting_matches_brute_force() {
        let cfg = SimConfig {
            range_noise_sd: 0.0,
            range_max: 100.0,
            ..SimConfig::default()
        };
        // The paper's worlds, and Easy with circles among its boxes.
        let mut round = crate::world::builtin("easy").unwrap();
        round.name = "round".into();
        for (center, radius) in [([-3.0, 0.0], 0.5), ([1.5, 1.0], 0.3), ([3.0, -3.0], 0.8)] {
            round
                .obstacles
                .push(crate::geometry::Circle { center, radius }.into());
        }
        for world in ["easy", "hard"]
            .map(|n| crate::world::builtin(n).unwrap())
            .into_iter()
            .chain([round])
        {
            let name = world.name.as_str();
            let lidar = Lidar::new(&world, &cfg);
            let mut rng = run_rng(1, name, "test", 0);
            for (origin, heading) in [
                ([-4.5, -4.5], 0.3),
                ([0.0, -1.5], -2.0),
                ([4.0, -1.0], 3.1),
                ([-2.0, 2.5], 1.0),
            ] {
                let s = lidar.scan(origin, heading, &mut rng);
                for (i, r) in s.ranges.iter().enumerate() {
                    let expect = brute_force(&world, origin, s.directions[i]);
                    assert!(
                        (r.unwrap() - expect).abs() < 1e-9,
                        "{name} {origin:?} beam {i}: {r:?} vs {expect}"
                    );
                }
            }
        }
    }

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
        let s = Lidar::new(&world, &cfg).scan([-4.5, -4.5], 0.0, &mut rng);
        let down = s.ranges[270].unwrap();
        assert!((down - 0.5).abs() < 0.01, "{down}");
        // Straight ahead along y = -4.5 nothing is within 3.5 m (the wall is 9.5 m away).
        assert_eq!(s.ranges[0], None);
        // With noise, the mean error over many beams stays small.
        let noisy = Lidar::new(&world, &SimConfig::default()).scan([-4.5, -4.5], 0.0, &mut rng);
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

    #[test]
    fn a_return_inside_the_minimum_range_is_invalid_not_empty() {
        let world = crate::world::builtin("easy").unwrap();
        let cfg = SimConfig::default();
        let lidar = Lidar::new(&world, &cfg);
        let mut rng = run_rng(1, "easy", "test", 0);
        // 0.1 m in front of the box at (-2.5, -2.5) (its face at x = -3):
        // inside the 0.12 m minimum range.
        let s = lidar.scan([-3.1, -2.5], 0.0, &mut rng);
        assert_eq!(s.ranges[0], Some(0.0));
        // Beams that meet the face far enough off-axis are measured.
        assert!(
            s.ranges[60].is_some_and(|r| r >= cfg.range_min),
            "{:?}",
            s.ranges[60]
        );

        // Mapping skips invalid beams: scanning from there many times leaves the
        // box in front as occupied as the first look from afar made it.
        let mut map = crate::sim::map::KnownMap::new(&world.bounds, &cfg);
        map.integrate(&lidar.scan([-4.0, -2.5], 0.0, &mut rng));
        let before = map.nearest_occupied([-3.1, -2.5], 0.5).unwrap();
        for _ in 0..30 {
            map.integrate(&lidar.scan([-3.1, -2.5], 0.0, &mut rng));
        }
        let after = map.nearest_occupied([-3.1, -2.5], 0.5).unwrap();
        assert!(
            (after - before).abs() < 1e-9 && after < 0.15,
            "the face was cleared: {before} then {after}"
        );
    }

    /// A scan placed at another pose keeps its ranges and turns its beams by the
    /// heading difference.
    #[test]
    fn a_scan_seen_from_another_pose() {
        let world = crate::world::builtin("easy").unwrap();
        let lidar = Lidar::new(&world, &SimConfig::default());
        let mut rng = run_rng(1, "easy", "test", 0);
        let s = lidar.scan([-4.5, -4.5], 0.3, &mut rng);
        let moved = s.clone().seen_from([-4.4, -4.6], 0.5);
        assert_eq!(moved.ranges, s.ranges);
        assert_eq!((moved.origin, moved.heading), ([-4.4, -4.6], 0.5));
        for (a, b) in s.directions.iter().zip(&moved.directions) {
            let turn = (b[1].atan2(b[0]) - a[1].atan2(a[0])).rem_euclid(std::f64::consts::TAU);
            assert!((turn - 0.2).abs() < 1e-12, "{turn}");
        }
    }
}
