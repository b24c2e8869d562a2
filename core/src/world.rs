//! The world model: bounds, start, goal, interior obstacles and walls, with
//! validation that names the offending field, and the paper's built-in worlds.
//!
//! `obstacles` are the interior boxes (the paper's safety metric uses their centres);
//! `walls` matter for sensing, collision and exact clearance only. The bounds always
//! act as walls too, so a world with no `walls` is still closed.

use crate::burger::FOOTPRINT_RADIUS;
use crate::geometry::{Point, Shape};
use serde::{Deserialize, Serialize};

/// The most boxes (obstacles plus walls) a world may hold.
pub const MAX_BOXES: usize = 10_000;

/// An axis-aligned rectangle that bounds the world.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "schema", derive(utoipa::ToSchema))]
#[serde(deny_unknown_fields)]
pub struct Bounds {
    /// Lower-left corner (m).
    #[cfg_attr(feature = "schema", schema(value_type = crate::schema::PointSchema))]
    pub min: Point,
    /// Upper-right corner (m).
    #[cfg_attr(feature = "schema", schema(value_type = crate::schema::PointSchema))]
    pub max: Point,
}

impl Bounds {
    /// Whether `p` lies at least `margin` inside the bounds.
    pub fn contains(&self, p: Point, margin: f64) -> bool {
        p[0] >= self.min[0] + margin
            && p[0] <= self.max[0] - margin
            && p[1] >= self.min[1] + margin
            && p[1] <= self.max[1] - margin
    }

    /// Signed distance from `p` to the nearest bound edge: positive inside.
    pub fn inner_distance(&self, p: Point) -> f64 {
        (p[0] - self.min[0])
            .min(self.max[0] - p[0])
            .min(p[1] - self.min[1])
            .min(self.max[1] - p[1])
    }

    /// Width and height (m).
    pub fn extent(&self) -> [f64; 2] {
        [self.max[0] - self.min[0], self.max[1] - self.min[1]]
    }
}

/// A world in pathlab's JSON form.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "schema", derive(utoipa::ToSchema))]
#[serde(deny_unknown_fields)]
pub struct World {
    /// Name, used in run identities and seeds; the service's id of the world.
    #[cfg_attr(
        feature = "schema",
        schema(pattern = "^[A-Za-z0-9][A-Za-z0-9._-]{0,63}$")
    )]
    pub name: String,
    /// The rectangle the robot may not leave.
    pub bounds: Bounds,
    /// Where every run starts (m).
    #[cfg_attr(feature = "schema", schema(value_type = crate::schema::PointSchema))]
    pub start: Point,
    /// Where every run should end (m).
    #[cfg_attr(feature = "schema", schema(value_type = crate::schema::PointSchema))]
    pub goal: Point,
    /// Interior obstacles: boxes `{"center", "size", "yaw"}` or circles
    /// `{"center", "radius"}` (obstacles and walls hold at most 10,000 together).
    #[serde(default)]
    #[cfg_attr(feature = "schema", schema(max_items = 10000))]
    pub obstacles: Vec<Shape>,
    /// Boxes that bound or partition the space (the wall ring of the paper's worlds).
    #[serde(default)]
    #[cfg_attr(feature = "schema", schema(max_items = 10000))]
    pub walls: Vec<Shape>,
    /// A benchmark's reference path from start to goal, if the world comes with
    /// one (m; at most 10,000 points): BARN's, whose length at 2 m/s is the t_opt
    /// of its score (docs/barn.md). Planning never reads it.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    #[cfg_attr(feature = "schema", schema(value_type = Vec<crate::schema::PointSchema>, max_items = 10000))]
    pub reference_path: Vec<Point>,
}

/// Why a world is not acceptable.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum WorldError {
    /// The JSON text does not describe a world.
    #[error("world JSON: {0}")]
    Json(String),
    /// A field holds a value the model cannot accept; the message starts with the
    /// field's path, e.g. `obstacles[3].size[0] must be > 0`.
    #[error("{field} {problem}")]
    Invalid {
        /// The field's path within the world JSON.
        field: String,
        /// What is wrong with it.
        problem: String,
    },
}

fn invalid(field: impl Into<String>, problem: impl Into<String>) -> WorldError {
    WorldError::Invalid {
        field: field.into(),
        problem: problem.into(),
    }
}

/// The farthest any coordinate or length of a world may reach (m): a physical
/// bound, so that every extent, plot range and grid size computed from a world
/// stays finite (bounds of +-1e308 once made an infinite range).
pub const MAX_COORDINATE: f64 = 1e6;

fn check_finite(field: &str, values: &[f64]) -> Result<(), WorldError> {
    for (i, v) in values.iter().enumerate() {
        if !(v.is_finite() && v.abs() <= MAX_COORDINATE) {
            return Err(invalid(
                format!("{field}[{i}]"),
                format!(
                    "must be a finite number from -{MAX_COORDINATE} to {MAX_COORDINATE} (got {v})"
                ),
            ));
        }
    }
    Ok(())
}

impl World {
    /// Parses and validates a world from JSON, with the Burger's footprint.
    pub fn from_json(text: &str) -> Result<World, WorldError> {
        let world: World =
            serde_json::from_str(text).map_err(|e| WorldError::Json(e.to_string()))?;
        world.validate(FOOTPRINT_RADIUS)?;
        Ok(world)
    }

    /// The world as pretty JSON, with every number at full precision.
    pub fn to_json_pretty(&self) -> String {
        serde_json::to_string_pretty(self).expect("a World always serialises")
    }

    /// The world mirrored across the diagonal y = x (x and y swapped), the frame in
    /// which the paper's printed paths fit its worlds (docs/metrics.md). A box keeps its
    /// size and turns from yaw θ to π/2 − θ, which is its exact mirror image.
    ///
    /// ```
    /// let easy = pathlab_core::world::builtin("easy").unwrap();
    /// let m = easy.mirrored();
    /// let c = easy.obstacles[0].center();
    /// assert_eq!(m.obstacles[0].center(), [c[1], c[0]]);
    /// assert_eq!(m.mirrored().obstacles[0].center(), c);
    /// ```
    pub fn mirrored(&self) -> World {
        let swap = |p: Point| [p[1], p[0]];
        World {
            name: self.name.clone(),
            bounds: Bounds {
                min: swap(self.bounds.min),
                max: swap(self.bounds.max),
            },
            start: swap(self.start),
            goal: swap(self.goal),
            obstacles: self.obstacles.iter().map(Shape::mirrored).collect(),
            walls: self.walls.iter().map(Shape::mirrored).collect(),
            reference_path: self.reference_path.iter().map(|&p| swap(p)).collect(),
        }
    }

    /// Every shape the robot can hit: obstacles, then walls.
    pub fn shapes(&self) -> impl Iterator<Item = &Shape> + Clone {
        self.obstacles.iter().chain(self.walls.iter())
    }

    /// Checks every rule of the model; the first violation is returned, naming its
    /// field. `footprint` is the robot radius by which boxes are inflated when
    /// checking that start and goal are free.
    pub fn validate(&self, footprint: f64) -> Result<(), WorldError> {
        if self.name.trim().is_empty() {
            return Err(invalid("name", "must not be empty"));
        }
        check_finite("bounds.min", &self.bounds.min)?;
        check_finite("bounds.max", &self.bounds.max)?;
        for axis in 0..2 {
            if self.bounds.max[axis] <= self.bounds.min[axis] {
                return Err(invalid(
                    format!("bounds.max[{axis}]"),
                    format!(
                        "must be > bounds.min[{axis}] ({} <= {})",
                        self.bounds.max[axis], self.bounds.min[axis]
                    ),
                ));
            }
        }
        let total = self.obstacles.len() + self.walls.len();
        if total > MAX_BOXES {
            return Err(invalid(
                "obstacles",
                format!("and walls hold {total} boxes; the limit is {MAX_BOXES}"),
            ));
        }
        if self.reference_path.len() > MAX_BOXES {
            return Err(invalid(
                "reference_path",
                format!(
                    "holds {} points; the limit is {MAX_BOXES}",
                    self.reference_path.len()
                ),
            ));
        }
        for (i, p) in self.reference_path.iter().enumerate() {
            check_finite(&format!("reference_path[{i}]"), p)?;
        }
        for (list, shapes) in [("obstacles", &self.obstacles), ("walls", &self.walls)] {
            for (i, shape) in shapes.iter().enumerate() {
                check_finite(&format!("{list}[{i}].center"), &shape.center())?;
                match shape {
                    Shape::Box(b) => {
                        check_finite(&format!("{list}[{i}].size"), &b.size)?;
                        if !b.yaw.is_finite() {
                            return Err(invalid(
                                format!("{list}[{i}].yaw"),
                                "must be a finite number",
                            ));
                        }
                        for axis in 0..2 {
                            if b.size[axis] <= 0.0 {
                                return Err(invalid(
                                    format!("{list}[{i}].size[{axis}]"),
                                    format!("must be > 0 (got {})", b.size[axis]),
                                ));
                            }
                        }
                    }
                    Shape::Circle(c) => {
                        if !(c.radius.is_finite() && c.radius > 0.0 && c.radius <= MAX_COORDINATE) {
                            return Err(invalid(
                                format!("{list}[{i}].radius"),
                                format!(
                                    "must be a finite number > 0 and at most {MAX_COORDINATE} (got {})",
                                    crate::occupancy::shown(c.radius)
                                ),
                            ));
                        }
                    }
                }
            }
        }
        for (field, p) in [("start", self.start), ("goal", self.goal)] {
            check_finite(field, &p)?;
            if !self.bounds.contains(p, footprint) {
                return Err(invalid(
                    field,
                    format!(
                        "({}, {}) must lie inside the bounds by at least the footprint radius {footprint}",
                        p[0], p[1]
                    ),
                ));
            }
            for (list, boxes) in [("obstacles", &self.obstacles), ("walls", &self.walls)] {
                if let Some(i) = boxes
                    .iter()
                    .position(|b| b.signed_distance_to_point(p) < footprint)
                {
                    return Err(invalid(
                        field,
                        format!(
                            "({}, {}) lies inside {list}[{i}] inflated by the footprint radius {footprint}",
                            p[0], p[1]
                        ),
                    ));
                }
            }
        }
        Ok(())
    }
}

/// The built-in worlds' JSON, compiled into the binary so that `--world easy` works
/// from any directory. The files are the SDF importer's output (see `worlds/`).
const BUILTIN: [(&str, &str); 3] = [
    ("easy", include_str!("../../worlds/easy.json")),
    ("medium", include_str!("../../worlds/medium.json")),
    ("hard", include_str!("../../worlds/hard.json")),
];

/// Names of the built-in worlds, in the paper's order.
pub fn builtin_names() -> impl Iterator<Item = &'static str> {
    BUILTIN.iter().map(|(n, _)| *n)
}

/// A built-in world by name (`easy`, `medium`, `hard`).
pub fn builtin(name: &str) -> Option<World> {
    BUILTIN
        .iter()
        .find(|(n, _)| *n == name)
        .map(|(_, text)| World::from_json(text).expect("built-in worlds are valid"))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::{Circle, OrientedBox};

    fn small() -> World {
        World {
            name: "t".into(),
            bounds: Bounds {
                min: [0.0, 0.0],
                max: [10.0, 10.0],
            },
            start: [1.0, 1.0],
            goal: [9.0, 9.0],
            obstacles: vec![OrientedBox::axis_aligned([5.0, 5.0], [1.0, 1.0]).into()],
            walls: vec![],
            reference_path: vec![],
        }
    }

    #[test]
    fn accepts_a_valid_world() {
        small().validate(FOOTPRINT_RADIUS).unwrap();
    }

    #[test]
    fn errors_name_the_field() {
        let mut w = small();
        w.obstacles
            .push(OrientedBox::axis_aligned([2.0, 2.0], [0.0, 1.0]).into());
        assert_eq!(
            w.validate(0.1).unwrap_err().to_string(),
            "obstacles[1].size[0] must be > 0 (got 0)"
        );
        let mut w = small();
        w.bounds.max[1] = -1.0;
        assert!(w
            .validate(0.1)
            .unwrap_err()
            .to_string()
            .starts_with("bounds.max[1] must be >"));
        let mut w = small();
        w.walls
            .push(OrientedBox::axis_aligned([1.0, f64::NAN], [1.0, 1.0]).into());
        assert_eq!(
            w.validate(0.1).unwrap_err().to_string(),
            "walls[0].center[1] must be a finite number from -1000000 to 1000000 (got NaN)"
        );
        // Physical bounds: a world of +-1e308 would give infinite extents.
        let mut w = small();
        w.bounds.min[0] = -1e308;
        assert!(w
            .validate(0.1)
            .unwrap_err()
            .to_string()
            .starts_with("bounds.min[0] must be a finite number from -1000000 to 1000000"));
        let mut w = small();
        w.obstacles.push(
            Circle {
                center: [2.0, 2.0],
                radius: 1e300,
            }
            .into(),
        );
        assert!(w
            .validate(0.1)
            .unwrap_err()
            .to_string()
            .starts_with("obstacles[1].radius must be a finite number > 0 and at most 1000000"));
        let mut w = small();
        w.goal = [5.0, 5.55];
        let e = w.validate(0.105).unwrap_err().to_string();
        assert!(
            e.starts_with("goal (5, 5.55) lies inside obstacles[0]"),
            "{e}"
        );
        let mut w = small();
        w.start = [11.0, 1.0];
        assert!(w
            .validate(0.1)
            .unwrap_err()
            .to_string()
            .starts_with("start (11, 1) must lie inside"));
        let mut w = small();
        w.obstacles = vec![OrientedBox::axis_aligned([2.0, 2.0], [0.1, 0.1]).into(); MAX_BOXES + 1];
        assert!(w
            .validate(0.1)
            .unwrap_err()
            .to_string()
            .contains("limit is 10000"));
    }

    #[test]
    fn json_errors_are_reported_not_panicked() {
        for text in [
            "",
            "{}",
            "[1,2]",
            r#"{"name":"x","bounds":{"min":[0,0],"max":[1e999,1]},"start":[0,0],"goal":[1,1]}"#,
            r#"{"name":"x","bounds":{"min":[0,0],"max":[1,1]},"start":[0,0],"goal":[1,1],"extra":1}"#,
        ] {
            assert!(World::from_json(text).is_err(), "{text}");
        }
        let e = World::from_json(
            r#"{"name":"x","bounds":{"min":[0,0],"max":[1,1]},"start":[0.5,0.5],"goal":[0.5,0.5],"colour":1}"#,
        )
        .unwrap_err()
        .to_string();
        assert!(e.contains("colour"), "{e}");
    }

    /// Mirroring is exact: every point's signed distance to every box is the
    /// mirrored point's distance to the mirrored box.
    #[test]
    fn mirroring_preserves_distances() {
        let w = builtin("hard").unwrap();
        let m = w.mirrored();
        for (b, mb) in w.shapes().zip(m.shapes()) {
            for i in 0..50 {
                let p = [-5.0 + 0.2 * i as f64, 4.7 - 0.19 * i as f64];
                let (d, md) = (
                    b.signed_distance_to_point(p),
                    mb.signed_distance_to_point([p[1], p[0]]),
                );
                assert!((d - md).abs() < 1e-9, "{b:?} at {p:?}: {d} vs {md}");
            }
        }
        assert_eq!(m.mirrored(), w);
    }

    #[test]
    fn builtin_worlds_load() {
        let names: Vec<_> = builtin_names().collect();
        assert_eq!(names, ["easy", "medium", "hard"]);
        for (name, n) in [("easy", 8), ("medium", 12), ("hard", 14)] {
            let w = builtin(name).unwrap();
            assert_eq!(w.obstacles.len(), n);
            assert_eq!(w.start, [-4.5, -4.5]);
            assert_eq!(w.goal, [4.5, 4.5]);
        }
        assert!(builtin("nope").is_none());
    }
}
