//! Path metrics, two ways (docs/metrics.md).
//!
//! * [`PaperMetrics`]: bit-for-bit what the paper's code computes, quirks included
//!   (slopes with m = 0 for vertical segments, a circular mean folded into [0, 2π),
//!   safety as the distance to the nearest obstacle *centre*, computed with the
//!   code's division-for-multiplication bug, [`paper_code_distance`]).
//! * [`ExactMetrics`]: what a roboticist means: mean absolute heading change, and
//!   the true clearance from the polyline to every box surface and the bounds.
//!
//! Both take the polyline through the turning points. A [`Scorer`] holds what is
//! worth building once per world (the k-d tree of obstacle centres).

use crate::burger::FOOTPRINT_RADIUS;
use crate::geometry::{dist, point_segment_distance, polyline_length, Point, Shape};
use crate::world::{Bounds, World};
use kiddo::{KdTree, SquaredEuclidean};
use serde::{Deserialize, Serialize};
use std::f64::consts::{FRAC_PI_2, PI, TAU};

/// The distance from `c` to the segment a→b as the paper's code computes it,
/// bug included (docs/metrics.md): the projection parameter t is the usual one, clamped
/// to [0, 1], but the "nearest point" is a + (b − a) / t (its `scale(v, t)`
/// divides where it should multiply), which is a for t = 0 and b for t = 1 and
/// lies beyond b in between. A zero-length segment gives |a − c|. The paper's
/// published safety values come from this, not from eqs. 10-11; the exact
/// metric set has the true distance.
pub fn paper_code_distance(c: Point, a: Point, b: Point) -> f64 {
    let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
    let l = dx.hypot(dy);
    if l == 0.0 {
        return dist(a, c);
    }
    let t = ((dx / l) * ((c[0] - a[0]) / l) + (dy / l) * ((c[1] - a[1]) / l)).clamp(0.0, 1.0);
    let nearest = if t == 0.0 {
        a
    } else {
        [a[0] + dx / t, a[1] + dy / t]
    };
    dist(nearest, c)
}

/// The paper's three numbers for a path.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "schema", derive(utoipa::ToSchema))]
pub struct PaperMetrics {
    /// Sum of segment lengths (m), eq. 6.
    pub length: f64,
    /// Circular mean of the slope-formula turn angles, in [0, 2π) (rad), eqs. 7–9.
    pub smoothness: f64,
    /// Minimum over segments of the distance from the segment to the obstacle centre
    /// nearest its midpoint (m), as the paper's code computes it (with its bug,
    /// see [`paper_code_distance`]; eqs. 10–11 describe the correct distance);
    /// `None` when the world has no obstacles.
    pub safety: Option<f64>,
}

/// The exact metrics for a path.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "schema", derive(utoipa::ToSchema))]
pub struct ExactMetrics {
    /// Sum of segment lengths (m).
    pub length: f64,
    /// Mean absolute heading change between consecutive non-degenerate segments
    /// (rad, in [0, π]); 0 for a straight path.
    pub smoothness: f64,
    /// Largest single heading change (rad).
    pub max_turn: f64,
    /// Signed minimum distance from the polyline to any box surface or the bounds
    /// (m); negative when the polyline enters a box, by the penetration depth.
    pub clearance: f64,
    /// `clearance` minus the robot's footprint radius; negative means a collision.
    pub margin: f64,
}

/// Both metric sets, as `pathlab evaluate` prints them.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "schema", derive(utoipa::ToSchema))]
pub struct Metrics {
    /// The paper's metrics.
    pub paper: PaperMetrics,
    /// The exact metrics.
    pub exact: ExactMetrics,
}

/// Why a path cannot be scored.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum MetricsError {
    /// Fewer than two points.
    #[error("a path needs at least 2 points, got {0}")]
    TooFewPoints(usize),
    /// A coordinate is NaN or infinite.
    #[error("path[{index}][{axis}] must be a finite number")]
    NonFinite {
        /// Point index.
        index: usize,
        /// 0 for x, 1 for y.
        axis: usize,
    },
    /// Every point is the same, so the path has no direction.
    #[error("all {0} points of the path are equal")]
    AllEqual(usize),
}

fn check_path(path: &[Point]) -> Result<(), MetricsError> {
    if path.len() < 2 {
        return Err(MetricsError::TooFewPoints(path.len()));
    }
    for (index, p) in path.iter().enumerate() {
        if let Some(axis) = p.iter().position(|v| !v.is_finite()) {
            return Err(MetricsError::NonFinite { index, axis });
        }
    }
    if path.iter().all(|p| *p == path[0]) {
        return Err(MetricsError::AllEqual(path.len()));
    }
    Ok(())
}

/// The paper's slope: dy/dx, with 0 for a vertical (or zero-length) segment.
fn paper_slope(a: Point, b: Point) -> f64 {
    let dx = b[0] - a[0];
    if dx == 0.0 {
        0.0
    } else {
        (b[1] - a[1]) / dx
    }
}

/// The paper's smoothness: see [`PaperMetrics::smoothness`]. A single segment has
/// no turn and scores 0.
pub fn paper_smoothness(path: &[Point]) -> f64 {
    let slopes: Vec<f64> = path.windows(2).map(|w| paper_slope(w[0], w[1])).collect();
    if slopes.len() < 2 {
        return 0.0;
    }
    let (mut sin_sum, mut cos_sum) = (0.0, 0.0);
    for m in slopes.windows(2) {
        let (m1, m2) = (m[0], m[1]);
        let den = 1.0 + m1 * m2;
        let angle = if den == 0.0 {
            FRAC_PI_2.copysign(m2 - m1)
        } else {
            ((m2 - m1) / den).atan()
        };
        sin_sum += angle.sin();
        cos_sum += angle.cos();
    }
    let n = (slopes.len() - 1) as f64;
    let mean = (sin_sum / n).atan2(cos_sum / n);
    (mean + TAU) % TAU
}

/// Scores paths in one world; build once, use for many paths.
pub struct Scorer<'w> {
    world: &'w World,
    centres: Vec<Point>,
    tree: KdTree<f64, 2>,
    footprint: f64,
}

impl<'w> Scorer<'w> {
    /// A scorer for `world` with the Burger's footprint radius.
    pub fn new(world: &'w World) -> Self {
        Scorer::with_footprint(world, FOOTPRINT_RADIUS)
    }

    /// A scorer whose margin subtracts `footprint` instead.
    pub fn with_footprint(world: &'w World, footprint: f64) -> Self {
        // Exact duplicates are dropped: they change no distance, and the k-d tree's
        // buckets cannot hold an unbounded number of equal points.
        let mut centres: Vec<Point> = world.obstacles.iter().map(|b| b.center()).collect();
        centres.sort_by(|a, b| a.partial_cmp(b).expect("validated worlds are finite"));
        centres.dedup();
        let mut tree = KdTree::new();
        for (i, c) in centres.iter().enumerate() {
            tree.add(c, i as u64);
        }
        Scorer {
            world,
            centres,
            tree,
            footprint,
        }
    }

    /// The paper's safety: see [`PaperMetrics::safety`].
    pub fn paper_safety(&self, path: &[Point]) -> Option<f64> {
        if self.centres.is_empty() {
            return None;
        }
        path.windows(2)
            .map(|w| {
                let mid = [0.5 * (w[0][0] + w[1][0]), 0.5 * (w[0][1] + w[1][1])];
                let nearest = self.tree.nearest_one::<SquaredEuclidean>(&mid);
                paper_code_distance(self.centres[nearest.item as usize], w[0], w[1])
            })
            .reduce(f64::min)
    }

    /// The paper's metrics for a path.
    pub fn paper(&self, path: &[Point]) -> Result<PaperMetrics, MetricsError> {
        check_path(path)?;
        Ok(PaperMetrics {
            length: polyline_length(path),
            smoothness: paper_smoothness(path),
            safety: self.paper_safety(path),
        })
    }

    /// The exact metrics for a path.
    pub fn exact(&self, path: &[Point]) -> Result<ExactMetrics, MetricsError> {
        check_path(path)?;
        let (smoothness, max_turn) = heading_changes(path);
        let clearance = clearance(self.world.shapes(), &self.world.bounds, path);
        Ok(ExactMetrics {
            length: polyline_length(path),
            smoothness,
            max_turn,
            clearance,
            margin: clearance - self.footprint,
        })
    }

    /// Both metric sets.
    pub fn evaluate(&self, path: &[Point]) -> Result<Metrics, MetricsError> {
        Ok(Metrics {
            paper: self.paper(path)?,
            exact: self.exact(path)?,
        })
    }
}

/// Both metric sets for one path in one world (builds a [`Scorer`] each call).
pub fn evaluate(world: &World, path: &[Point]) -> Result<Metrics, MetricsError> {
    Scorer::new(world).evaluate(path)
}

/// (mean, max) absolute heading change between consecutive non-degenerate segments.
pub fn heading_changes(path: &[Point]) -> (f64, f64) {
    let headings: Vec<f64> = path
        .windows(2)
        .filter(|w| w[0] != w[1])
        .map(|w| (w[1][1] - w[0][1]).atan2(w[1][0] - w[0][0]))
        .collect();
    if headings.len() < 2 {
        return (0.0, 0.0);
    }
    let turns = headings.windows(2).map(|h| {
        let d = (h[1] - h[0]).rem_euclid(TAU);
        if d > PI {
            TAU - d
        } else {
            d
        }
    });
    let (sum, max) = turns.fold((0.0, 0.0f64), |(s, m), t| (s + t, m.max(t)));
    (sum / (headings.len() - 1) as f64, max)
}

/// Signed minimum distance from a polyline to a set of boxes and the inside of the
/// bounds (see [`ExactMetrics::clearance`]).
pub fn clearance<'a>(
    shapes: impl Iterator<Item = &'a Shape> + Clone,
    bounds: &Bounds,
    path: &[Point],
) -> f64 {
    // The distance to an axis-aligned edge is linear along a segment, so the bounds'
    // minimum is at a vertex.
    let mut best = path
        .iter()
        .map(|p| bounds.inner_distance(*p))
        .fold(f64::INFINITY, f64::min);
    for w in path.windows(2) {
        for b in shapes.clone() {
            // Cheap lower bound first: the circumscribed circle.
            if point_segment_distance(b.center(), w[0], w[1]) - b.circumradius() >= best {
                continue;
            }
            best = best.min(b.signed_distance_to_segment(w[0], w[1]));
        }
    }
    best
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::world::Bounds;

    fn one_box_world() -> World {
        World {
            name: "box".into(),
            bounds: Bounds {
                min: [-5.0, -5.0],
                max: [5.0, 5.0],
            },
            start: [-4.0, 0.0],
            goal: [4.0, 0.0],
            obstacles: vec![
                crate::geometry::OrientedBox::axis_aligned([0.0, 0.0], [1.0, 1.0]).into(),
            ],
            walls: vec![],
            reference_path: vec![],
        }
    }

    #[test]
    fn clearance_along_a_face_and_through_a_box() {
        let w = one_box_world();
        // Parallel to the top face at 0.4 m: clearance 0.4, margin 0.4 - 0.105.
        let m = evaluate(&w, &[[-4.0, 0.9], [4.0, 0.9]]).unwrap();
        assert!(
            (m.exact.clearance - 0.4).abs() < 1e-9,
            "{}",
            m.exact.clearance
        );
        assert!((m.exact.margin - 0.295).abs() < 1e-9);
        // Straight through the box: negative clearance (the penetration depth).
        let m = evaluate(&w, &[[-4.0, 0.0], [4.0, 0.0]]).unwrap();
        assert!(
            (m.exact.clearance + 0.5).abs() < 1e-6,
            "{}",
            m.exact.clearance
        );
        assert!(m.exact.margin < 0.0);
        // Near the bounds: the wall at y = 5 is 0.2 m away.
        let m = evaluate(&w, &[[-4.0, 4.8], [4.0, 4.8]]).unwrap();
        assert!((m.exact.clearance - 0.2).abs() < 1e-9);
        // Paper safety, as the paper's code has it: t = 0.5 for the centre
        // (0, 0), so its "nearest point" is a + (b − a) / 0.5 = (12, 4.8), not
        // the true foot (0, 4.8) at 4.8 m.
        assert!((m.paper.safety.unwrap() - 12f64.hypot(4.8)).abs() < 1e-12);
        assert_eq!(
            paper_code_distance([0.0, 0.0], [-4.0, 4.8], [-4.0, 4.8]),
            4.0f64.hypot(4.8)
        );
        assert_eq!(
            paper_code_distance([-5.0, 0.0], [-4.0, 4.8], [4.0, 4.8]),
            1.0f64.hypot(4.8)
        );
        assert_eq!(
            paper_code_distance([9.0, 0.0], [-4.0, 4.8], [4.0, 4.8]),
            5.0f64.hypot(4.8)
        );
    }

    #[test]
    fn smoothness_both_ways() {
        // A right-angle turn, then straight on.
        let p = [[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [1.0, 2.0]];
        let (mean, max) = heading_changes(&p);
        assert!((mean - FRAC_PI_2 / 2.0).abs() < 1e-12 && (max - FRAC_PI_2).abs() < 1e-12);
        // The paper's slope quirk: the vertical segments have m = 0, so it sees no turn.
        assert_eq!(paper_smoothness(&p), 0.0);
        // A small right turn gives a slightly negative mean, which folds to nearly 2π.
        let p = [[0.0, 0.0], [1.0, 0.0], [2.0, -0.1]];
        let s = paper_smoothness(&p);
        assert!((s - (TAU - 0.1f64.atan())).abs() < 1e-12, "{s}");
        // Perpendicular slopes hit the 1 + m1 m2 = 0 case: +π/2.
        let p = [[0.0, 0.0], [1.0, 1.0], [2.0, 0.0]];
        assert!((paper_smoothness(&p) - (TAU - FRAC_PI_2)).abs() < 1e-12);
    }

    #[test]
    fn degenerate_paths_are_errors() {
        let w = one_box_world();
        assert_eq!(
            evaluate(&w, &[[0.0, 0.0]]),
            Err(MetricsError::TooFewPoints(1))
        );
        assert_eq!(
            evaluate(&w, &[[1.0, 1.0], [1.0, 1.0]]),
            Err(MetricsError::AllEqual(2))
        );
        assert_eq!(
            evaluate(&w, &[[1.0, 1.0], [1.0, f64::NAN]])
                .unwrap_err()
                .to_string(),
            "path[1][1] must be a finite number"
        );
    }

    /// Circles: the exact clearance is the centre's distance minus the radius,
    /// and the paper's safety measures to the circle's centre like a box's.
    #[test]
    fn circles_in_both_metric_sets() {
        let w = World {
            name: "round".into(),
            bounds: crate::world::Bounds {
                min: [-5.0, -5.0],
                max: [5.0, 5.0],
            },
            start: [-4.0, 0.0],
            goal: [4.0, 0.0],
            obstacles: vec![crate::geometry::Circle {
                center: [0.0, 0.0],
                radius: 1.0,
            }
            .into()],
            walls: vec![],
            reference_path: vec![],
        };
        let m = evaluate(&w, &[[-4.0, 1.5], [4.0, 1.5]]).unwrap();
        assert!(
            (m.exact.clearance - 0.5).abs() < 1e-12,
            "{}",
            m.exact.clearance
        );
        assert!((m.exact.margin - (0.5 - FOOTPRINT_RADIUS)).abs() < 1e-12);
        // The paper code's distance to the centre (0, 0) from this segment.
        let expect = paper_code_distance([0.0, 0.0], [-4.0, 1.5], [4.0, 1.5]);
        assert_eq!(m.paper.safety, Some(expect));
        // Straight through: penetration depth is the radius.
        let m = evaluate(&w, &[[-4.0, 0.0], [4.0, 0.0]]).unwrap();
        assert!((m.exact.clearance + 1.0).abs() < 1e-12);
    }
}

#[cfg(test)]
mod kd_stress {
    use super::*;

    #[test]
    fn many_obstacles_on_one_line_do_not_break_the_tree() {
        // 10,000 boxes sharing one x coordinate (and duplicates): the k-d tree must
        // cope with a split axis on which every point is equal.
        let mut w = World {
            name: "line".into(),
            bounds: Bounds {
                min: [-1.0, -1.0],
                max: [20001.0, 20001.0],
            },
            start: [-0.5, -0.5],
            goal: [20000.5, 20000.5],
            obstacles: vec![],
            walls: vec![],
            reference_path: vec![],
        };
        for i in 0..5000 {
            let b: Shape =
                crate::geometry::OrientedBox::axis_aligned([5.0, 2.0 * i as f64 + 1.0], [0.5, 0.5])
                    .into();
            w.obstacles.push(b);
            w.obstacles.push(b);
        }
        w.validate(FOOTPRINT_RADIUS).unwrap();
        let m = evaluate(&w, &[[0.0, 0.0], [10.0, 0.0]]).unwrap();
        // The centre nearest the midpoint is (5, 1); the paper's code measures
        // from (0, 0) + (10, 0) / 0.5 = (20, 0) to it.
        assert!((m.paper.safety.unwrap() - 15f64.hypot(1.0)).abs() < 1e-12);
    }
}
