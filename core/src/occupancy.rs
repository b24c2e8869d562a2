//! Occupancy maps in the shape of ROS's `nav_msgs/OccupancyGrid` (docs/maps.md): what
//! fleet software already has (from SLAM, saved by map_server) and asks paths on.
//!
//! A map is `width` x `height` square cells of `resolution` metres, cell (0, 0) at
//! `origin` (its lower-left corner, x right, y up), `data` row-major from that cell,
//! each value 0 (free) to 100 (occupied) or -1 (unknown). Importing one from a
//! map_server YAML and its image is [`crate::import::rosmap`]'s job.

use serde::{Deserialize, Serialize};

/// The most cells a map may hold (width x height), checked before anything the
/// size of the map is allocated.
pub const MAX_CELLS: usize = 16 * 1024 * 1024;

/// The coarsest cell a map may have (m): far past any real map (ROS maps are
/// 0.01 to 1 m a cell), and small enough that a map's extent stays finite.
pub const MAX_RESOLUTION: f64 = 100.0;

/// The farthest a map's origin may lie from (0, 0) on either axis (m), and the
/// largest yaw magnitude (rad): physical bounds, so that every coordinate a
/// map's cells reach is finite (an origin near 1e308 once made an infinite plot
/// range whose tick loop never ended).
pub const MAX_ORIGIN: f64 = 1e6;

/// An occupancy map, as pathlab's map JSON and the API carry it.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "schema", derive(utoipa::ToSchema))]
#[serde(deny_unknown_fields)]
pub struct OccupancyMap {
    /// Name; the service's id of the map.
    #[cfg_attr(
        feature = "schema",
        schema(pattern = "^[A-Za-z0-9][A-Za-z0-9._-]{0,63}$")
    )]
    pub name: String,
    /// Cell size (m), > 0.
    pub resolution: f64,
    /// Pose of cell (0, 0)'s lower-left corner: x (m), y (m), yaw (rad; as in ROS,
    /// kept but not applied).
    #[cfg_attr(feature = "schema", schema(value_type = Vec<f64>, min_items = 3, max_items = 3))]
    pub origin: [f64; 3],
    /// Columns.
    #[serde(deserialize_with = "crate::integral::unsigned")]
    pub width: usize,
    /// Rows.
    #[serde(deserialize_with = "crate::integral::unsigned")]
    pub height: usize,
    /// Row-major from cell (0, 0): 0..100, or -1 for unknown.
    #[serde(deserialize_with = "crate::integral::signed_list")]
    pub data: Vec<i8>,
}

/// A map's size and placement without its cells (ROS's `nav_msgs/MapMetaData`).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "schema", derive(utoipa::ToSchema))]
pub struct MapInfo {
    /// Cell size (m).
    pub resolution: f64,
    /// Pose of cell (0, 0)'s lower-left corner: x (m), y (m), yaw (rad).
    #[cfg_attr(feature = "schema", schema(value_type = Vec<f64>, min_items = 3, max_items = 3))]
    pub origin: [f64; 3],
    /// Columns.
    pub width: usize,
    /// Rows.
    pub height: usize,
}

/// Why a map is not acceptable; the message names the field.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{field}: {message}")]
pub struct MapError {
    /// The field's path, e.g. `data[12]`.
    pub field: String,
    /// What is wrong with it.
    pub message: String,
}

/// A number as an error message shows it: in exponent form when plain digits
/// would run to dozens (1e308 has 309 of them).
pub(crate) fn shown(v: f64) -> String {
    if v.is_finite() && v != 0.0 && !(1e-4..1e7).contains(&v.abs()) {
        format!("{v:e}")
    } else {
        format!("{v}")
    }
}

fn invalid(field: impl Into<String>, message: impl Into<String>) -> MapError {
    MapError {
        field: field.into(),
        message: message.into(),
    }
}

/// Whether `width` x `height` cells stay within [`MAX_CELLS`].
pub fn check_size(width: usize, height: usize) -> Result<usize, MapError> {
    match width.checked_mul(height) {
        Some(n) if n <= MAX_CELLS => Ok(n),
        _ => Err(invalid(
            "width",
            format!("{width} x {height} cells is over the limit of {MAX_CELLS}"),
        )),
    }
}

impl OccupancyMap {
    /// Checks every rule: a usable name, a resolution in (0, [`MAX_RESOLUTION`]],
    /// an origin within [`MAX_ORIGIN`] on each axis, at least one cell and at most [`MAX_CELLS`], `data` of width x height
    /// values each in -1..=100.
    pub fn validate(&self) -> Result<(), MapError> {
        let name_ok = !self.name.is_empty()
            && self.name.len() <= 64
            && self.name.as_bytes()[0].is_ascii_alphanumeric()
            && self
                .name
                .bytes()
                .all(|b| b.is_ascii_alphanumeric() || b"._-".contains(&b));
        if !name_ok {
            return Err(invalid(
                "name",
                format!(
                    "{:?} must be 1 to 64 letters, digits, '.', '_' or '-', starting with a letter or digit",
                    self.name
                ),
            ));
        }
        if !(self.resolution.is_finite()
            && self.resolution > 0.0
            && self.resolution <= MAX_RESOLUTION)
        {
            return Err(invalid(
                "resolution",
                format!(
                    "must be a number > 0 and at most {MAX_RESOLUTION} m (got {})",
                    shown(self.resolution)
                ),
            ));
        }
        for (i, v) in self.origin.iter().enumerate() {
            if !(v.is_finite() && v.abs() <= MAX_ORIGIN) {
                return Err(invalid(
                    format!("origin[{i}]"),
                    format!(
                        "must be a number from -{MAX_ORIGIN} to {MAX_ORIGIN} (got {})",
                        shown(*v)
                    ),
                ));
            }
        }
        if self.width == 0 || self.height == 0 {
            return Err(invalid(
                "width",
                format!("the map must have cells ({} x {})", self.width, self.height),
            ));
        }
        let n = check_size(self.width, self.height)?;
        if self.data.len() != n {
            return Err(invalid(
                "data",
                format!("holds {} values; width x height is {n}", self.data.len()),
            ));
        }
        if let Some(i) = self.data.iter().position(|&v| !(-1..=100).contains(&v)) {
            return Err(invalid(
                format!("data[{i}]"),
                format!(
                    "{} is not an occupancy (0..100, or -1 unknown)",
                    self.data[i]
                ),
            ));
        }
        Ok(())
    }

    /// Its size and placement.
    pub fn info(&self) -> MapInfo {
        MapInfo {
            resolution: self.resolution,
            origin: self.origin,
            width: self.width,
            height: self.height,
        }
    }

    /// The map of `info` and `data`, named `name` (unchecked: see [`Self::validate`]).
    pub fn from_info(name: String, info: MapInfo, data: Vec<i8>) -> OccupancyMap {
        OccupancyMap {
            name,
            resolution: info.resolution,
            origin: info.origin,
            width: info.width,
            height: info.height,
            data,
        }
    }

    /// x min, y min, x max, y max (m), ignoring the yaw as ROS's planners do.
    pub fn bounds(&self) -> [f64; 4] {
        let [x, y, _] = self.origin;
        [
            x,
            y,
            x + self.width as f64 * self.resolution,
            y + self.height as f64 * self.resolution,
        ]
    }

    /// The value of cell (x, y), x along a row from the origin, y up.
    pub fn at(&self, x: usize, y: usize) -> i8 {
        self.data[y * self.width + x]
    }

    /// The map as compact JSON.
    pub fn to_json(&self) -> String {
        serde_json::to_string(self).expect("maps serialise")
    }
}

/// A synthetic indoor map for benchmarks and load runs, `cells` x `cells` of 5 cm
/// from the origin: rooms of 5 m (100 cells) walled by 2-cell walls, each wall
/// with a 1 m door at a seeded place, and three 0.4 m crates per room. The same
/// map for the same size, always. `cells` must be a positive multiple of 100.
pub fn indoor(cells: usize) -> OccupancyMap {
    assert!(
        cells > 0 && cells.is_multiple_of(100),
        "indoor maps are a multiple of 100 cells wide"
    );
    let mut data = vec![0i8; cells * cells];
    let mut s = 0x2545_f491_4f6c_dd1du64;
    let mut next = move |n: usize| {
        s ^= s << 13;
        s ^= s >> 7;
        s ^= s << 17;
        (s % n as u64) as usize
    };
    let room = 100;
    let mut put = |x: usize, y: usize, v: i8| data[y * cells + x] = v;
    for k in (room..cells).step_by(room) {
        for along in 0..cells {
            for t in 0..2 {
                put(k + t, along, 100);
                put(along, k + t, 100);
            }
        }
        // A 20-cell (1 m) door in every room's stretch of this wall, both ways.
        for start in (0..cells).step_by(room) {
            let (across, up) = (start + 10 + next(room - 40), start + 10 + next(room - 40));
            for d in 0..20 {
                for t in 0..2 {
                    put(k + t, across + d, 0);
                    put(up + d, k + t, 0);
                }
            }
        }
    }
    // Three 0.4 m crates per room.
    for ry in (0..cells).step_by(room) {
        for rx in (0..cells).step_by(room) {
            for _ in 0..3 {
                let (x, y) = (rx + 15 + next(room - 40), ry + 15 + next(room - 40));
                for dy in 0..8 {
                    for dx in 0..8 {
                        put(x + dx, y + dy, 100);
                    }
                }
            }
        }
    }
    OccupancyMap {
        name: format!("indoor{cells}"),
        resolution: 0.05,
        origin: [0.0, 0.0, 0.0],
        width: cells,
        height: cells,
        data,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn map() -> OccupancyMap {
        OccupancyMap {
            name: "lab".into(),
            resolution: 0.05,
            origin: [-1.0, -2.0, 0.0],
            width: 3,
            height: 2,
            data: vec![0, 0, 100, -1, 0, 50],
        }
    }

    #[test]
    fn validation_names_the_field() {
        map().validate().unwrap();
        let mut m = map();
        m.data[4] = 101;
        assert_eq!(
            m.validate().unwrap_err().to_string(),
            "data[4]: 101 is not an occupancy (0..100, or -1 unknown)"
        );
        let mut m = map();
        m.data.pop();
        assert!(m
            .validate()
            .unwrap_err()
            .to_string()
            .starts_with("data: holds 5 values"));
        let mut m = map();
        m.resolution = 0.0;
        assert!(m
            .validate()
            .unwrap_err()
            .to_string()
            .starts_with("resolution"));
        let mut m = map();
        m.name = "../etc".into();
        assert!(m.validate().unwrap_err().to_string().starts_with("name"));
        assert!(check_size(5000, 5000).is_err());
        assert_eq!(check_size(4096, 4096), Ok(MAX_CELLS));
    }

    #[test]
    fn json_round_trips() {
        let m = map();
        let back: OccupancyMap = serde_json::from_str(&m.to_json()).unwrap();
        assert_eq!(back, m);
        assert_eq!(back.at(2, 0), 100);
        assert_eq!(back.at(0, 1), -1);
    }
}
