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

/// Euclidean distance between two points. (A plain square root: `hypot`'s guard
/// against overflow costs several times more and coordinates here are metres.)
#[inline]
pub fn dist(a: Point, b: Point) -> f64 {
    let (dx, dy) = (a[0] - b[0], a[1] - b[1]);
    (dx * dx + dy * dy).sqrt()
}

/// Total Euclidean length of a polyline (0 for fewer than two points): the one
/// definition metrics, planners, path queries and BARN's t_opt all use.
pub fn polyline_length(path: &[Point]) -> f64 {
    path.windows(2).map(|w| dist(w[0], w[1])).sum()
}

/// `x.floor() as i64`, without the libm call `floor` becomes on baseline x86-64
/// (exact for |x| < 2⁶³; the map code calls it for every cell it visits).
#[inline]
pub fn floor_i64(x: f64) -> i64 {
    let i = x as i64;
    if (i as f64) > x {
        i.saturating_sub(1)
    } else {
        i
    }
}

/// `x.ceil() as i64`, likewise.
#[inline]
pub fn ceil_i64(x: f64) -> i64 {
    let i = x as i64;
    if (i as f64) < x {
        i.saturating_add(1)
    } else {
        i
    }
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
#[cfg_attr(feature = "schema", derive(utoipa::ToSchema))]
#[serde(deny_unknown_fields)]
pub struct OrientedBox {
    /// Centre of the box (m).
    #[cfg_attr(feature = "schema", schema(value_type = crate::schema::PointSchema))]
    pub center: Point,
    /// Full width and height along the box's own axes (m), both > 0.
    #[cfg_attr(feature = "schema", schema(value_type = crate::schema::SizeSchema))]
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
        0.5 * (self.size[0] * self.size[0] + self.size[1] * self.size[1]).sqrt()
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
        let (ox, oy) = (lx.max(0.0), ly.max(0.0));
        let outside = (ox * ox + oy * oy).sqrt();
        outside + lx.max(ly).min(0.0)
    }

    /// Distance along a ray from `origin` in unit direction `dir` to the box's
    /// surface, or `None` if the ray misses. An origin inside the box gives 0.
    pub fn ray_distance(&self, origin: Point, dir: Point) -> Option<f64> {
        let (s, c) = self.yaw.sin_cos();
        self.ray_distance_rotated(c, s, origin, dir)
    }

    /// [`ray_distance`](Self::ray_distance) with the box's `cos(yaw)` and `sin(yaw)`
    /// supplied, for callers that cast many rays at one box.
    #[inline]
    pub fn ray_distance_rotated(&self, c: f64, s: f64, origin: Point, dir: Point) -> Option<f64> {
        let (dx, dy) = (origin[0] - self.center[0], origin[1] - self.center[1]);
        // Origin and direction in the box's frame, then the slab test.
        let o = [c * dx + s * dy, -s * dx + c * dy];
        let d = [c * dir[0] + s * dir[1], -s * dir[0] + c * dir[1]];
        let half = [0.5 * self.size[0], 0.5 * self.size[1]];
        let (mut t_min, mut t_max) = (f64::NEG_INFINITY, f64::INFINITY);
        for a in 0..2 {
            if d[a].abs() < 1e-15 {
                if o[a].abs() > half[a] {
                    return None;
                }
            } else {
                let inv = 1.0 / d[a];
                let t1 = (-half[a] - o[a]) * inv;
                let t2 = (half[a] - o[a]) * inv;
                t_min = t_min.max(t1.min(t2));
                t_max = t_max.min(t1.max(t2));
            }
        }
        (t_max >= t_min.max(0.0)).then(|| t_min.max(0.0))
    }

    /// Unsigned distance from the segment `a`–`b` to the box (0 when they touch),
    /// in closed form: for disjoint convex shapes in the plane the minimum is
    /// attained at a vertex of one of them, so it is the least of the segment's end
    /// distances and the corners' distances to the segment. Cheaper than
    /// [`signed_distance_to_segment`](Self::signed_distance_to_segment), for hot loops.
    pub fn distance_to_segment(&self, a: Point, b: Point) -> f64 {
        let len = dist(a, b);
        if len > 0.0 {
            let dir = [(b[0] - a[0]) / len, (b[1] - a[1]) / len];
            if self.ray_distance(a, dir).is_some_and(|t| t <= len) {
                return 0.0;
            }
        } else if self.signed_distance_to_point(a) <= 0.0 {
            return 0.0;
        }
        let mut d = self
            .signed_distance_to_point(a)
            .min(self.signed_distance_to_point(b));
        for c in self.corners() {
            d = d.min(point_segment_distance(c, a, b));
        }
        d.max(0.0)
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

/// A disc: the shape of BARN's cylinders (docs/barn.md), and of any `<cylinder>` or
/// `<sphere>` an SDF world holds.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "schema", derive(utoipa::ToSchema))]
#[serde(deny_unknown_fields)]
pub struct Circle {
    /// Centre of the disc (m).
    #[cfg_attr(feature = "schema", schema(value_type = crate::schema::PointSchema))]
    pub center: Point,
    /// Radius (m), > 0.
    #[cfg_attr(feature = "schema", schema(exclusive_minimum = 0.0))]
    pub radius: f64,
}

impl Circle {
    /// Signed distance from a point: positive outside, negative inside.
    pub fn signed_distance_to_point(&self, p: Point) -> f64 {
        dist(p, self.center) - self.radius
    }

    /// Distance along a ray from `origin` in unit direction `dir` to the circle,
    /// or `None` if the ray misses. An origin inside gives 0.
    pub fn ray_distance(&self, origin: Point, dir: Point) -> Option<f64> {
        let o = [origin[0] - self.center[0], origin[1] - self.center[1]];
        let c = o[0] * o[0] + o[1] * o[1] - self.radius * self.radius;
        if c <= 0.0 {
            return Some(0.0);
        }
        let b = o[0] * dir[0] + o[1] * dir[1];
        let disc = b * b - c;
        if disc < 0.0 || b > 0.0 {
            // Misses, or the circle lies behind the origin.
            return None;
        }
        Some(-b - disc.sqrt())
    }

    /// Signed distance from the segment `a`–`b`: the gap when apart, minus the
    /// penetration depth (radius minus the centre's distance) when it enters.
    /// Exact in closed form.
    pub fn signed_distance_to_segment(&self, a: Point, b: Point) -> f64 {
        point_segment_distance(self.center, a, b) - self.radius
    }

    /// Axis-aligned bounding box as (min, max).
    pub fn aabb(&self) -> (Point, Point) {
        let [x, y] = self.center;
        let r = self.radius;
        ([x - r, y - r], [x + r, y + r])
    }
}

/// One obstacle or wall: a box or a circle. In JSON a box is
/// `{"center", "size", "yaw"}` and a circle `{"center", "radius"}`; which one an
/// entry is follows from its fields, so worlds written before circles existed
/// read as they did.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
#[cfg_attr(feature = "schema", derive(utoipa::ToSchema))]
#[serde(untagged)]
pub enum Shape {
    /// A rectangle of any orientation.
    Box(OrientedBox),
    /// A disc.
    Circle(Circle),
}

impl<'de> Deserialize<'de> for Shape {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Shape, D::Error> {
        use serde::de::Error;
        // Every field either shape may have, so that the error names what is
        // missing or extra instead of serde's "did not match any variant".
        #[derive(Deserialize)]
        #[serde(deny_unknown_fields)]
        struct Raw {
            center: Point,
            size: Option<[f64; 2]>,
            yaw: Option<f64>,
            radius: Option<f64>,
        }
        let raw = Raw::deserialize(d)?;
        match (raw.size, raw.radius) {
            (Some(size), None) => Ok(Shape::Box(OrientedBox {
                center: raw.center,
                size,
                yaw: raw.yaw.unwrap_or(0.0),
            })),
            (None, Some(radius)) if raw.yaw.is_none() => Ok(Shape::Circle(Circle {
                center: raw.center,
                radius,
            })),
            (None, Some(_)) => Err(D::Error::custom("a circle has center and radius, no yaw")),
            (Some(_), Some(_)) => Err(D::Error::custom(
                "an obstacle is a box (center, size, yaw) or a circle (center, radius), not both",
            )),
            (None, None) => Err(D::Error::custom(
                "missing field `size` (a box) or `radius` (a circle)",
            )),
        }
    }
}

impl From<OrientedBox> for Shape {
    fn from(b: OrientedBox) -> Shape {
        Shape::Box(b)
    }
}

impl From<Circle> for Shape {
    fn from(c: Circle) -> Shape {
        Shape::Circle(c)
    }
}

impl Shape {
    /// The box, if it is one.
    pub fn as_box(&self) -> Option<&OrientedBox> {
        match self {
            Shape::Box(b) => Some(b),
            Shape::Circle(_) => None,
        }
    }

    /// The circle, if it is one.
    pub fn as_circle(&self) -> Option<&Circle> {
        match self {
            Shape::Circle(c) => Some(c),
            Shape::Box(_) => None,
        }
    }

    /// The centre (what the paper's safety measures to).
    pub fn center(&self) -> Point {
        match self {
            Shape::Box(b) => b.center,
            Shape::Circle(c) => c.center,
        }
    }

    /// Radius of the circle around the centre that holds the whole shape.
    pub fn circumradius(&self) -> f64 {
        match self {
            Shape::Box(b) => b.circumradius(),
            Shape::Circle(c) => c.radius,
        }
    }

    /// Axis-aligned bounding box as (min, max).
    pub fn aabb(&self) -> (Point, Point) {
        match self {
            Shape::Box(b) => b.aabb(),
            Shape::Circle(c) => c.aabb(),
        }
    }

    /// Signed distance from a point: positive outside, negative inside.
    pub fn signed_distance_to_point(&self, p: Point) -> f64 {
        match self {
            Shape::Box(b) => b.signed_distance_to_point(p),
            Shape::Circle(c) => c.signed_distance_to_point(p),
        }
    }

    /// Distance along a ray to the surface, `None` on a miss, 0 from inside.
    pub fn ray_distance(&self, origin: Point, dir: Point) -> Option<f64> {
        match self {
            Shape::Box(b) => b.ray_distance(origin, dir),
            Shape::Circle(c) => c.ray_distance(origin, dir),
        }
    }

    /// Unsigned distance from the segment `a`–`b` (0 when they touch).
    pub fn distance_to_segment(&self, a: Point, b: Point) -> f64 {
        match self {
            Shape::Box(bx) => bx.distance_to_segment(a, b),
            Shape::Circle(c) => c.signed_distance_to_segment(a, b).max(0.0),
        }
    }

    /// Signed distance from the segment `a`–`b`: minus the penetration depth when
    /// it enters the shape.
    pub fn signed_distance_to_segment(&self, a: Point, b: Point) -> f64 {
        match self {
            Shape::Box(bx) => bx.signed_distance_to_segment(a, b),
            Shape::Circle(c) => c.signed_distance_to_segment(a, b),
        }
    }

    /// The shape mirrored across the diagonal y = x.
    pub fn mirrored(&self) -> Shape {
        let swap = |p: Point| [p[1], p[0]];
        match self {
            Shape::Box(b) => Shape::Box(OrientedBox {
                center: swap(b.center),
                size: b.size,
                yaw: std::f64::consts::FRAC_PI_2 - b.yaw,
            }),
            Shape::Circle(c) => Shape::Circle(Circle {
                center: swap(c.center),
                radius: c.radius,
            }),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Seeded coordinates in [-5, 5) (xorshift), for the random-segment checks.
    fn coordinates(mut s: u64) -> impl FnMut() -> f64 {
        move || {
            s ^= s << 13;
            s ^= s >> 7;
            s ^= s << 17;
            (s % 10_000) as f64 / 1000.0 - 5.0
        }
    }

    #[test]
    fn fast_floor_and_ceil() {
        for x in [-2.5, -2.0, -0.3, 0.0, 0.7, 3.0, 1e15 + 0.5, -1e15 - 0.5] {
            assert_eq!(floor_i64(x), x.floor() as i64, "{x}");
            assert_eq!(ceil_i64(x), x.ceil() as i64, "{x}");
        }
    }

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
    fn closed_form_segment_distance_agrees_with_parry() {
        let b = OrientedBox {
            center: [0.3, -0.2],
            size: [1.2, 0.7],
            yaw: 0.4,
        };
        let mut next = coordinates(12345);
        for _ in 0..2000 {
            let (a, c) = ([next(), next()], [next(), next()]);
            let fast = b.distance_to_segment(a, c);
            let exact = b.signed_distance_to_segment(a, c).max(0.0);
            assert!(
                (fast - exact).abs() < 1e-9,
                "{a:?} {c:?}: {fast} vs {exact}"
            );
        }
    }

    #[test]
    fn ray_hits_and_misses() {
        let b = OrientedBox::axis_aligned([2.0, 0.0], [1.0, 1.0]);
        assert_eq!(b.ray_distance([0.0, 0.0], [1.0, 0.0]), Some(1.5));
        assert_eq!(b.ray_distance([0.0, 0.0], [-1.0, 0.0]), None);
        assert_eq!(b.ray_distance([0.0, 0.0], [0.0, 1.0]), None);
        assert_eq!(b.ray_distance([2.0, 0.0], [0.0, 1.0]), Some(0.0));
        let r = std::f64::consts::FRAC_1_SQRT_2;
        let t = b.ray_distance([0.0, -1.0], [r, r]).unwrap();
        assert!((t - 1.5 * 2f64.sqrt()).abs() < 1e-12, "{t}");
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

    #[test]
    fn circle_distances_and_rays() {
        let c = Circle {
            center: [1.0, 2.0],
            radius: 0.5,
        };
        assert!((c.signed_distance_to_point([4.0, 6.0]) - 4.5).abs() < 1e-12);
        assert!((c.signed_distance_to_point([1.0, 2.0]) + 0.5).abs() < 1e-12);
        assert_eq!(c.ray_distance([-1.0, 2.0], [1.0, 0.0]), Some(1.5));
        assert_eq!(c.ray_distance([-1.0, 2.0], [-1.0, 0.0]), None);
        assert_eq!(c.ray_distance([-1.0, 3.0], [1.0, 0.0]), None);
        assert_eq!(c.ray_distance([1.2, 2.0], [0.0, 1.0]), Some(0.0));
        // A tangent ray grazes at the touching point.
        let t = c.ray_distance([-1.0, 2.5], [1.0, 0.0]).unwrap();
        assert!((t - 2.0).abs() < 1e-6, "{t}");
        // Segment through the middle: penetration is the radius.
        assert!((c.signed_distance_to_segment([0.0, 2.0], [2.0, 2.0]) + 0.5).abs() < 1e-12);
        assert!((c.signed_distance_to_segment([0.0, 3.0], [2.0, 3.0]) - 0.5).abs() < 1e-12);
    }

    /// parry2d's ball agrees with the closed forms.
    #[test]
    fn circle_segment_distance_agrees_with_parry() {
        use parry2d_f64::shape::Ball;
        let c = Circle {
            center: [0.3, -0.2],
            radius: 0.7,
        };
        let ball = Ball::new(c.radius);
        let iso = Isometry2::translation(c.center[0], c.center[1]);
        let mut next = coordinates(99);
        for _ in 0..2000 {
            let (a, b) = ([next(), next()], [next(), next()]);
            if a == b {
                continue;
            }
            let seg = Segment::new(Point2::new(a[0], a[1]), Point2::new(b[0], b[1]));
            let d = query::distance(&Isometry2::identity(), &seg, &iso, &ball).unwrap();
            let ours = Shape::Circle(c).distance_to_segment(a, b);
            assert!((ours - d).abs() < 1e-9, "{a:?} {b:?}: {ours} vs {d}");
        }
    }

    #[test]
    fn shapes_read_from_their_fields() {
        let b: Shape = serde_json::from_str(r#"{"center": [1, 2], "size": [3, 4]}"#).unwrap();
        assert_eq!(
            b,
            Shape::Box(OrientedBox::axis_aligned([1.0, 2.0], [3.0, 4.0]))
        );
        let c: Shape = serde_json::from_str(r#"{"center": [1, 2], "radius": 0.5}"#).unwrap();
        assert_eq!(
            c,
            Shape::Circle(Circle {
                center: [1.0, 2.0],
                radius: 0.5
            })
        );
        assert_eq!(
            serde_json::to_string(&c).unwrap(),
            r#"{"center":[1.0,2.0],"radius":0.5}"#
        );
        for (text, needle) in [
            (
                r#"{"center": [1, 2]}"#,
                "missing field `size` (a box) or `radius` (a circle)",
            ),
            (
                r#"{"center": [1, 2], "size": [1, 1], "radius": 1}"#,
                "not both",
            ),
            (r#"{"center": [1, 2], "radius": 1, "yaw": 1}"#, "no yaw"),
            (
                r#"{"center": [1, 2], "radius": 1, "colour": 1}"#,
                "unknown field `colour`",
            ),
            (r#"{"radius": 1}"#, "missing field `center`"),
        ] {
            let e = serde_json::from_str::<Shape>(text).unwrap_err().to_string();
            assert!(e.contains(needle), "{text}: {e}");
        }
    }
}
