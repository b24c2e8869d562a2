//! The robot's body as it collides with the true world: the disc of radius
//! `footprint` (the Burger), or an oriented rectangle centred on the robot
//! (the Jackal's 0.42 x 0.33 m, docs/barn.md), turning with it.
//!
//! Circles against the rectangle are closed form (the circle's centre in the
//! robot's frame, clamped to the rectangle); boxes go through parry2d.

use super::SimConfig;
use crate::geometry::{dist, Point, Shape};
use crate::world::Bounds;
use nalgebra::{Isometry2, Vector2};
use parry2d_f64::query;
use parry2d_f64::shape::Cuboid;

/// What collides.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Body {
    /// A disc of this radius (m).
    Disc(f64),
    /// A rectangle: half its length along the heading, half its width (m).
    Rect {
        /// Half the length (m).
        half_length: f64,
        /// Half the width (m).
        half_width: f64,
    },
}

impl Body {
    /// The body `cfg` describes: a rectangle when `footprint_length` and
    /// `footprint_width` are set (grown by `body_margin` on every side), else
    /// the disc of radius `footprint`.
    pub fn of(cfg: &SimConfig) -> Body {
        if cfg.footprint_length > 0.0 && cfg.footprint_width > 0.0 {
            Body::Rect {
                half_length: 0.5 * cfg.footprint_length + cfg.body_margin,
                half_width: 0.5 * cfg.footprint_width + cfg.body_margin,
            }
        } else {
            Body::Disc(cfg.footprint)
        }
    }

    /// Radius of the circle around the robot's centre that holds the body.
    pub fn circumradius(&self) -> f64 {
        match *self {
            Body::Disc(r) => r,
            Body::Rect {
                half_length,
                half_width,
            } => half_length.hypot(half_width),
        }
    }

    /// Whether the body at `p` facing `theta` touches a shape or leaves the bounds.
    pub fn collides(&self, p: Point, theta: f64, shapes: &[Shape], bounds: &Bounds) -> bool {
        match *self {
            // The disc as the run loop always tested it (so the Burger's runs
            // stay as they were, to the bit).
            Body::Disc(r) => {
                bounds.inner_distance(p) < r
                    || shapes.iter().any(|s| s.signed_distance_to_point(p) < r)
            }
            Body::Rect {
                half_length,
                half_width,
            } => {
                let (s, c) = theta.sin_cos();
                let corners = [(1.0, 1.0), (1.0, -1.0), (-1.0, 1.0), (-1.0, -1.0)].map(|(a, b)| {
                    [
                        p[0] + c * a * half_length - s * b * half_width,
                        p[1] + s * a * half_length + c * b * half_width,
                    ]
                });
                if corners.iter().any(|&q| bounds.inner_distance(q) < 0.0) {
                    return true;
                }
                let reach = self.circumradius();
                shapes.iter().any(|shape| {
                    if dist(shape.center(), p) > reach + shape.circumradius() {
                        return false;
                    }
                    match shape {
                        Shape::Circle(circle) => {
                            let (dx, dy) = (circle.center[0] - p[0], circle.center[1] - p[1]);
                            let (lx, ly) = (c * dx + s * dy, -s * dx + c * dy);
                            let qx = lx.clamp(-half_length, half_length);
                            let qy = ly.clamp(-half_width, half_width);
                            (lx - qx).hypot(ly - qy) < circle.radius
                        }
                        Shape::Box(b) => {
                            let robot = (
                                Isometry2::new(Vector2::new(p[0], p[1]), theta),
                                Cuboid::new(Vector2::new(half_length, half_width)),
                            );
                            let other = (
                                Isometry2::new(Vector2::new(b.center[0], b.center[1]), b.yaw),
                                Cuboid::new(Vector2::new(0.5 * b.size[0], 0.5 * b.size[1])),
                            );
                            query::intersection_test(&robot.0, &robot.1, &other.0, &other.1)
                                .unwrap_or(true)
                        }
                    }
                })
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::{Circle, OrientedBox};

    fn bounds() -> Bounds {
        Bounds {
            min: [-10.0, -10.0],
            max: [10.0, 10.0],
        }
    }

    /// The Jackal's rectangle passes a gap its covering disc cannot, head on,
    /// and not turned across it.
    #[test]
    fn a_rectangle_turns_with_the_robot() {
        let body = Body::Rect {
            half_length: 0.21,
            half_width: 0.165,
        };
        // Two posts 0.4 m apart (centres 0.475 m apart, radius 0.0375):
        // wider than the Jackal, narrower than it is long.
        let posts = [
            Shape::Circle(Circle {
                center: [0.0, 0.2375],
                radius: 0.0375,
            }),
            Shape::Circle(Circle {
                center: [0.0, -0.2375],
                radius: 0.0375,
            }),
        ];
        assert!(!body.collides([0.0, 0.0], 0.0, &posts, &bounds()));
        assert!(body.collides([0.0, 0.0], std::f64::consts::FRAC_PI_2, &posts, &bounds()));
        assert!(Body::Disc(0.27).collides([0.0, 0.0], 0.0, &posts, &bounds()));
        // A box just clear of the front, then touching it once turned by 45°.
        let wall = [Shape::Box(OrientedBox::axis_aligned(
            [0.5, 0.0],
            [0.5, 2.0],
        ))];
        assert!(!body.collides([0.0, 0.0], 0.0, &wall, &bounds()));
        assert!(body.collides([0.0, 0.0], std::f64::consts::FRAC_PI_4, &wall, &bounds()));
        // The bounds, by the corners.
        assert!(!body.collides([9.75, 0.0], 0.0, &[], &bounds()));
        assert!(body.collides([9.75, 0.0], std::f64::consts::FRAC_PI_4, &[], &bounds()));
    }
}
