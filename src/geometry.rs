//! Plane geometry shared by worlds, metrics and rasterisation.
//!
//! Points are plain `[f64; 2]` so that they serialise as JSON pairs; the few exact
//! queries that need a real collision library (segment to oriented box, with
//! penetration depth) go through `parry2d`.

use nalgebra::{Isometry2, Point2, Vector2};
use parry2d_f64::query;
use parry2d_f64::shape::{Cuboid, Segment};
use serde::{Deserialize, Serialize};

/// A point or vector in the plane, in metres.
pub type Point = [f64; 2];

/// Euclidean distance between two points.
pub fn dist(a: Point, b: Point) -> f64 {
    (a[0] - b[0]).hypot(a[1] - b[1])
}

/// Distance from `p` to the closed segment `a`–`b` (a point-to-point distance when
/// the segment has zero length).
pub fn point_segment_distance(p: Point, a: Point, b: Point) -> f64 {
    let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
    let len2 = dx * dx + dy * dy;
    if len2 == 0.0 {
        return dist(p, a);
    }
    let t = (((p[0] - a[0]) * dx + (p[1] - a[1]) * dy) / len2).clamp(0.0, 1.0);
    dist(p, [a[0] + t * dx, a[1] + t * dy])
}

/// A rectangle of any orientation: the shape of every obstacle and wall.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct OrientedBox {
    /// Centre of the box (m).
    pub center: Point,
    /// Full width and height along the box's own axes (m).
    pub size: [f64; 2],
    /// Rotation about the centre, counter-clockwise (rad).
    #[serde(default)]
    pub yaw: f64,
}

impl OrientedBox {
    /// An axis-aligned box.
    pub fn axis_aligned(center: Point, size: [f64; 2]) -> Self {
        OrientedBox {
            center,
            size,
            yaw: 0.0,
        }
    }

    /// Radius of the circle around the centre that holds the whole box.
    pub fn circumradius(&self) -> f64 {
        0.5 * self.size[0].hypot(self.size[1])
    }

    /// The four corners, counter-clockwise.
    pub fn corners(&self) -> [Point; 4] {
        let (s, c) = self.yaw.sin_cos();
        let (hx, hy) = (0.5 * self.size[0], 0.5 * self.size[1]);
        [(-hx, -hy), (hx, -hy), (hx, hy), (-hx, hy)].map(|(lx, ly)| {
            [
                self.center[0] + c * lx - s * ly,
                self.center[1] + s * lx + c * ly,
            ]
        })
    }

    /// Axis-aligned bounding box as (min, max).
    pub fn aabb(&self) -> (Point, Point) {
        let cs = self.corners();
        let mut lo = cs[0];
        let mut hi = cs[0];
        for p in &cs[1..] {
            lo = [lo[0].min(p[0]), lo[1].min(p[1])];
            hi = [hi[0].max(p[0]), hi[1].max(p[1])];
        }
        (lo, hi)
    }

    /// Signed distance from a point to the box: positive outside, negative inside
    /// (minus the depth to the nearest face).
    pub fn signed_distance_to_point(&self, p: Point) -> f64 {
        let (s, c) = self.yaw.sin_cos();
        let (dx, dy) = (p[0] - self.center[0], p[1] - self.center[1]);
        // Into the box's frame, then the standard box SDF.
        let lx = (c * dx + s * dy).abs() - 0.5 * self.size[0];
        let ly = (-s * dx + c * dy).abs() - 0.5 * self.size[1];
        let outside = lx.max(0.0).hypot(ly.max(0.0));
        outside + lx.max(ly).min(0.0)
    }

    fn parry(&self) -> (Isometry2<f64>, Cuboid) {
        (
            Isometry2::new(Vector2::new(self.center[0], self.center[1]), self.yaw),
            Cuboid::new(Vector2::new(0.5 * self.size[0], 0.5 * self.size[1])),
        )
    }

    /// Signed distance from the segment `a`–`b` to the box, computed by parry2d:
    /// the gap when they are apart, minus the penetration depth when the segment
    /// enters the box.
    pub fn signed_distance_to_segment(&self, a: Point, b: Point) -> f64 {
        let (iso, cuboid) = self.parry();
        if a == b {
            return self.signed_distance_to_point(a);
        }
        let seg = Segment::new(Point2::new(a[0], a[1]), Point2::new(b[0], b[1]));
        let id = Isometry2::identity();
        // Both queries are supported for segment/cuboid pairs; fall back to the
        // closed-form point distance only if parry ever says otherwise.
        match query::distance(&id, &seg, &iso, &cuboid) {
            Ok(d) if d > 0.0 => d,
            Ok(_) => match query::contact(&id, &seg, &iso, &cuboid, 0.0) {
                Ok(Some(c)) => c.dist.min(0.0),
                _ => 0.0,
            },
            Err(_) => self
                .signed_distance_to_point(a)
                .min(self.signed_distance_to_point(b)),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn point_segment_distance_cases() {
        assert_eq!(
            point_segment_distance([0.0, 1.0], [-1.0, 0.0], [1.0, 0.0]),
            1.0
        );
        assert_eq!(
            point_segment_distance([3.0, 4.0], [0.0, 0.0], [0.0, 0.0]),
            5.0
        );
        // Beyond the end: distance to the end point, not to the infinite line.
        assert_eq!(
            point_segment_distance([4.0, 3.0], [0.0, 0.0], [1.0, 0.0]),
            18f64.sqrt()
        );
    }

    #[test]
    fn box_signed_distances() {
        let b = OrientedBox::axis_aligned([0.0, 0.0], [2.0, 1.0]);
        assert!((b.signed_distance_to_point([3.0, 0.0]) - 2.0).abs() < 1e-12);
        assert!((b.signed_distance_to_point([0.0, 0.0]) + 0.5).abs() < 1e-12);
        assert!((b.signed_distance_to_point([4.0, 4.5]) - 5.0).abs() < 1e-12);
        // A segment parallel to the long face at 0.3 m.
        let d = b.signed_distance_to_segment([-3.0, 0.8], [3.0, 0.8]);
        assert!((d - 0.3).abs() < 1e-9, "{d}");
        // Straight through the middle: penetration depth is half the short side.
        let d = b.signed_distance_to_segment([-3.0, 0.0], [3.0, 0.0]);
        assert!((d + 0.5).abs() < 1e-6, "{d}");
    }

    #[test]
    fn rotated_box_corner_distance() {
        // A unit square turned 45°: its corner sits at x = √2/2.
        let b = OrientedBox {
            center: [0.0, 0.0],
            size: [1.0, 1.0],
            yaw: std::f64::consts::FRAC_PI_4,
        };
        let d = b.signed_distance_to_point([1.0, 0.0]);
        assert!((d - (1.0 - 0.5f64.sqrt())).abs() < 1e-12);
        let d = b.signed_distance_to_segment([1.0, -1.0], [1.0, 1.0]);
        assert!((d - (1.0 - 0.5f64.sqrt())).abs() < 1e-9);
    }
}
