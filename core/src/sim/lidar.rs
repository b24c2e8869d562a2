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
    /// Sensor heading (rad); with a full circle beam `i` points at
    /// `heading + i * 2π / n`, with a field of view f < 2π at
    /// `heading - f/2 + i * f / (n - 1)`.
    pub heading: f64,
    /// Whether the beams go all around (else they span a fan in front, and the
    /// region they sweep is closed at the sensor).
    pub full_circle: bool,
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

/// Where a configuration's beams point, relative to the sensor's heading.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Layout {
    /// The first beam's angle (rad).
    pub first_angle: f64,
    /// The angle from one beam to the next (rad).
    pub step: f64,
    /// Whether the beams go all around.
    pub full_circle: bool,
}

impl Layout {
    /// `cfg.beams` beams over `cfg.lidar_fov_deg`: all around from the heading
    /// on at 360°, else a fan centred on the heading, both ends included.
    pub fn of(cfg: &SimConfig) -> Layout {
        let n = cfg.beams;
        let fov = cfg.lidar_fov_deg.to_radians();
        let full_circle = cfg.lidar_fov_deg >= 360.0;
        let (first_angle, step) = if full_circle {
            (0.0, TAU / n as f64)
        } else if n > 1 {
            (-0.5 * fov, fov / (n - 1) as f64)
        } else {
            (0.0, fov)
        };
        Layout {
            first_angle,
            step,
            full_circle,
        }
    }
}

/// (cos, sin) of beam `i`'s angle `first + step * i`, for `n` beams.
fn relative_beams(first: f64, step: f64, n: usize) -> Vec<(f64, f64)> {
    (0..n)
        .map(|i| (first + step * i as f64).sin_cos())
        .map(|(s, c)| (c, s))
        .collect()
}

/// The unit vectors of beams at (cos, sin) `beams` from a sensor at `heading`:
/// the one rotation both the LiDAR and a scan received over the wire use, so
/// that the same angles give the same directions to the bit.
fn rotate_beams(beams: &[(f64, f64)], heading: f64) -> Vec<Point> {
    let (hs, hc) = heading.sin_cos();
    beams
        .iter()
        .map(|&(c, s)| [hc * c - hs * s, hs * c + hc * s])
        .collect()
}

/// The beams of scans that come as angles (a ROS LaserScan's `angle_min` and
/// `angle_increment`), kept for the next scan of the same shape: a robot's
/// scans all have one.
#[derive(Clone, Debug, Default)]
pub struct BeamTable {
    shape: Option<(u64, u64, usize)>,
    beams: Vec<(f64, f64)>,
}

impl BeamTable {
    /// The unit vectors of `n` beams from `first` (rad, from the sensor's
    /// heading) in steps of `step`, for a sensor at `heading`.
    pub fn directions(&mut self, first: f64, step: f64, n: usize, heading: f64) -> Vec<Point> {
        let shape = (first.to_bits(), step.to_bits(), n);
        if self.shape != Some(shape) {
            self.beams = relative_beams(first, step, n);
            self.shape = Some(shape);
        }
        rotate_beams(&self.beams, heading)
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
    /// The first beam's angle relative to the heading, and the step between beams.
    first_angle: f64,
    step: f64,
    full_circle: bool,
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
        let Layout {
            first_angle,
            step,
            full_circle,
        } = Layout::of(cfg);
        Lidar {
            frames: world.shapes().map(|b| Frame::new(*b)).collect(),
            bounds: world.bounds,
            beams: relative_beams(first_angle, step, cfg.beams),
            first_angle,
            step,
            full_circle,
            range_min: cfg.range_min,
            range_max: cfg.range_max,
            noise: Normal::new(0.0, cfg.range_noise_sd).expect("validated: sd is finite and >= 0"),
        }
    }

    /// Casts one scan from `origin` at `heading`; noise is drawn from `rng`, one
    /// draw per beam in beam order whatever the beams hit.
    pub fn scan(&self, origin: Point, heading: f64, rng: &mut RunRng) -> Scan {
        let n = self.beams.len();
        let directions = rotate_beams(&self.beams, heading);
        let mut t: Vec<f64> = directions
            .iter()
            .map(|d| bounds_distance(&self.bounds, origin, *d))
            .collect();
        let step = self.step;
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
            let mut cast = |i: usize| {
                if let Some(d) = f.ray(origin, directions[i]) {
                    if d < t[i] {
                        t[i] = d;
                    }
                }
            };
            if self.full_circle {
                let first = ((base + lo - heading) / step).floor() as i64;
                let last = ((base + hi - heading) / step).ceil() as i64;
                for k in first..=last.min(first + n as i64 - 1) {
                    cast(k.rem_euclid(n as i64) as usize);
                }
            } else {
                // The fan covers relative angles from first_angle on; the sector,
                // relative to the heading, may sit a turn either way of it.
                let rel = (base - heading + PI).rem_euclid(TAU) - PI;
                for shift in [-TAU, 0.0, TAU] {
                    let first = ((rel + lo + shift - self.first_angle) / step)
                        .floor()
                        .max(0.0);
                    let last = ((rel + hi + shift - self.first_angle) / step)
                        .ceil()
                        .min((n - 1) as f64);
                    if first > last {
                        continue;
                    }
                    for k in first as usize..=last as usize {
                        cast(k);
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
            full_circle: self.full_circle,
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

    /// A 270° fan (the Jackal's UST-10LX): every beam as brute force casts it,
    /// none behind the robot, and mapping leaves what is behind unknown.
    #[test]
    fn a_fan_sees_ahead_and_not_behind() {
        let cfg = SimConfig {
            range_noise_sd: 0.0,
            range_max: 100.0,
            beams: 1081,
            lidar_fov_deg: 270.0,
            ..SimConfig::default()
        };
        let mut world = crate::world::builtin("hard").unwrap();
        world.obstacles.push(
            crate::geometry::Circle {
                center: [-3.0, 1.0],
                radius: 0.4,
            }
            .into(),
        );
        let lidar = Lidar::new(&world, &cfg);
        let mut rng = run_rng(1, "hard", "test", 0);
        for (origin, heading) in [
            ([-4.5, -4.5], 0.3),
            ([0.0, -1.5], -2.0),
            ([4.0, -1.0], 3.1),
            ([-2.0, 2.5], 1.0),
        ] {
            let s = lidar.scan(origin, heading, &mut rng);
            assert!(!s.full_circle);
            assert_eq!(s.ranges.len(), 1081);
            for (i, r) in s.ranges.iter().enumerate() {
                let d = s.directions[i];
                // Beam i's angle from the heading.
                let a = (d[1].atan2(d[0]) - heading + PI).rem_euclid(TAU) - PI;
                let expect_a = -0.75 * PI + 1.5 * PI * i as f64 / 1080.0;
                assert!(
                    (a - expect_a).abs() < 1e-9 || (a - expect_a).abs() > TAU - 1e-9,
                    "beam {i}: {a} vs {expect_a}"
                );
                let expect = brute_force(&world, origin, d);
                assert!(
                    (r.unwrap() - expect).abs() < 1e-9,
                    "{origin:?} beam {i}: {r:?} vs {expect}"
                );
            }
        }
        // Mapping in an empty room: 1 m behind the robot stays unseen, 1 m ahead
        // and 1 m to the side (within the fan) are free.
        let room = World {
            name: "room".into(),
            bounds: Bounds {
                min: [-5.0, -5.0],
                max: [5.0, 5.0],
            },
            start: [0.0, 0.0],
            goal: [1.0, 0.0],
            obstacles: vec![],
            walls: vec![],
            reference_path: vec![],
        };
        let fan = SimConfig {
            beams: 1081,
            lidar_fov_deg: 270.0,
            ..SimConfig::default()
        };
        let mut map = crate::sim::map::KnownMap::new(&room.bounds, &fan);
        map.integrate(&Lidar::new(&room, &fan).scan([0.0, 0.0], 0.0, &mut rng));
        assert_eq!(map.log_odds_at([-1.0, 0.0]), Some(0.0), "behind: unseen");
        assert!(map.log_odds_at([1.0, 0.0]).unwrap() < 0.0, "ahead: free");
        assert!(map.log_odds_at([0.0, 1.0]).unwrap() < 0.0, "beside: free");
    }
}
