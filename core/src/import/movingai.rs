//! Moving AI benchmark formats: octile `.map` grids and `.scen` problem lists
//! (<https://movingai.com/benchmarks/formats.html>).
//!
//! `.map`: `type octile`, `height H`, `width W`, `map`, then H rows of W characters;
//! `.` and `G` are passable, `@`, `O`, `T` (and, for robots, `S` swamp and `W` water)
//! are blocked. `.scen`: `version 1`, then one tab-separated problem per line:
//! bucket, map, width, height, start x, start y, goal x, goal y, optimal length.
//! Coordinates are (column, row), row 0 at the top.

use super::ImportError;
use crate::geometry::{OrientedBox, Point, Shape};
use crate::grid::{Cell, Grid};
use crate::world::{Bounds, World};

fn err(msg: String) -> ImportError {
    ImportError::MovingAi(msg)
}

/// Parses an octile `.map` into a grid with 1-unit cells, origin at (0, 0); grid
/// cell (x, y) is map column x, row y.
pub fn parse_map(text: &str) -> Result<Grid, ImportError> {
    let mut lines = text.lines().enumerate();
    let mut header = |key: &str| -> Result<String, ImportError> {
        let (no, line) = lines
            .next()
            .ok_or_else(|| err(format!("missing header line '{key}'")))?;
        let mut parts = line.split_whitespace();
        if parts.next() != Some(key) {
            return Err(err(format!(
                "line {}: expected '{key}', found {line:?}",
                no + 1
            )));
        }
        Ok(parts.collect::<Vec<_>>().join(" "))
    };
    let kind = header("type")?;
    if kind != "octile" {
        return Err(err(format!(
            "line 1: map type is {kind:?}; only 'octile' is supported"
        )));
    }
    let parse_dim = |s: String, what: &str| -> Result<usize, ImportError> {
        match s.parse::<usize>() {
            Ok(v) if (1..=1 << 15).contains(&v) => Ok(v),
            _ => Err(err(format!("{what} {s:?} must be an integer in 1..=32768"))),
        }
    };
    let height = parse_dim(header("height")?, "height")?;
    let width = parse_dim(header("width")?, "width")?;
    header("map")?;
    if width * height > crate::grid::DEFAULT_MAX_CELLS {
        return Err(err(format!(
            "a {width}x{height} map holds {} cells; the limit is {}",
            width * height,
            crate::grid::DEFAULT_MAX_CELLS
        )));
    }
    let mut blocked = Vec::with_capacity(width * height);
    for row in 0..height {
        let (no, line) = lines
            .next()
            .ok_or_else(|| err(format!("map ends after {row} of {height} rows")))?;
        let line = line.trim_end_matches('\r');
        if line.chars().count() != width {
            return Err(err(format!(
                "line {}: row {row} has {} cells, expected {width}",
                no + 1,
                line.chars().count()
            )));
        }
        for (col, ch) in line.chars().enumerate() {
            blocked.push(match ch {
                '.' | 'G' => false,
                '@' | 'O' | 'T' | 'S' | 'W' => true,
                other => {
                    return Err(err(format!(
                        "line {}: column {col} holds {other:?}, not a map character",
                        no + 1
                    )))
                }
            });
        }
    }
    Ok(Grid::from_blocked(width, height, blocked, [0.0, 0.0], 1.0))
}

/// One benchmark problem.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Problem {
    /// Difficulty bucket.
    pub bucket: u32,
    /// Start cell (column, row).
    pub start: Cell,
    /// Goal cell (column, row).
    pub goal: Cell,
    /// Optimal octile length with no corner cutting.
    pub optimal: f64,
}

/// Parses a `.scen` file.
pub fn parse_scen(text: &str) -> Result<Vec<Problem>, ImportError> {
    let mut out = Vec::new();
    for (no, line) in text.lines().enumerate() {
        let line = line.trim_end_matches('\r');
        if no == 0 && line.starts_with("version") {
            continue;
        }
        if line.trim().is_empty() {
            continue;
        }
        let f: Vec<&str> = line.split('\t').collect();
        if f.len() != 9 {
            return Err(err(format!(
                "scen line {}: expected 9 tab-separated fields, found {}",
                no + 1,
                f.len()
            )));
        }
        let int = |i: usize, what: &str| -> Result<u32, ImportError> {
            f[i].trim().parse::<u32>().map_err(|_| {
                err(format!(
                    "scen line {}: {what} {:?} is not an integer",
                    no + 1,
                    f[i]
                ))
            })
        };
        let optimal: f64 = f[8]
            .trim()
            .parse()
            .ok()
            .filter(|v: &f64| v.is_finite() && *v >= 0.0)
            .ok_or_else(|| {
                err(format!(
                    "scen line {}: optimal length {:?} is not a number >= 0",
                    no + 1,
                    f[8]
                ))
            })?;
        out.push(Problem {
            bucket: int(0, "bucket")?,
            start: Cell::new(int(4, "start x")?, int(5, "start y")?),
            goal: Cell::new(int(6, "goal x")?, int(7, "goal y")?),
            optimal,
        });
    }
    Ok(out)
}

/// Turns a `.map` into a world: `cell_size`-metre cells, north up (map row 0 is the
/// top edge, at y = height * cell_size), each horizontal run of blocked cells merged
/// into one obstacle box. Start and goal default to the centres of the first and last
/// passable cells in reading order.
pub fn map_to_world(
    text: &str,
    name: &str,
    cell_size: f64,
    start: Option<Point>,
    goal: Option<Point>,
) -> Result<World, ImportError> {
    if !(cell_size.is_finite() && cell_size > 0.0) {
        return Err(err(format!(
            "cell size {cell_size} must be a finite number > 0"
        )));
    }
    let grid = parse_map(text)?;
    let (w, h) = (grid.width(), grid.height());
    let centre = |col: usize, row: usize| -> Point {
        [
            (col as f64 + 0.5) * cell_size,
            (h as f64 - row as f64 - 0.5) * cell_size,
        ]
    };
    let mut obstacles = Vec::new();
    let mut free = Vec::new();
    for row in 0..h {
        let mut col = 0;
        while col < w {
            if !grid.is_blocked(Cell::new(col as u32, row as u32)) {
                free.push((col, row));
                col += 1;
                continue;
            }
            let first = col;
            while col < w && grid.is_blocked(Cell::new(col as u32, row as u32)) {
                col += 1;
            }
            let run = (col - first) as f64;
            let c0 = centre(first, row);
            obstacles.push(Shape::Box(OrientedBox::axis_aligned(
                [c0[0] + 0.5 * (run - 1.0) * cell_size, c0[1]],
                [run * cell_size, cell_size],
            )));
        }
    }
    let (first, last) = match (free.first(), free.last()) {
        (Some(f), Some(l)) => (*f, *l),
        _ => return Err(err("the map has no passable cell".into())),
    };
    let world = World {
        name: name.to_string(),
        bounds: Bounds {
            min: [0.0, 0.0],
            max: [w as f64 * cell_size, h as f64 * cell_size],
        },
        start: start.unwrap_or_else(|| centre(first.0, first.1)),
        goal: goal.unwrap_or_else(|| centre(last.0, last.1)),
        obstacles,
        walls: vec![],
        reference_path: vec![],
    };
    // A 1-unit cell is wider than the Burger, so the usual footprint check applies.
    world.validate(crate::burger::FOOTPRINT_RADIUS.min(0.25 * cell_size))?;
    Ok(world)
}

#[cfg(test)]
mod tests {
    use super::*;

    const MAP: &str = "type octile\nheight 3\nwidth 4\nmap\n.@@.\n....\nT..G\n";

    #[test]
    fn parses_map_and_world() {
        let g = parse_map(MAP).unwrap();
        assert_eq!((g.width(), g.height()), (4, 3));
        assert!(g.is_blocked(Cell::new(1, 0)) && g.is_blocked(Cell::new(0, 2)));
        assert!(!g.is_blocked(Cell::new(3, 2)));
        let w = map_to_world(MAP, "m", 1.0, None, None).unwrap();
        // Row 0's run "@@" becomes one 2x1 box at the top.
        assert_eq!(w.obstacles.len(), 2);
        assert_eq!(w.obstacles[0].center(), [2.0, 2.5]);
        assert_eq!(w.obstacles[0].as_box().unwrap().size, [2.0, 1.0]);
        assert_eq!(w.start, [0.5, 2.5]);
        assert_eq!(w.goal, [3.5, 0.5]);
    }

    #[test]
    fn malformed_maps_name_the_line() {
        let e = parse_map("type octile\nheight 3\nwidth 4\nmap\n.@@.\n..x.\n").unwrap_err();
        assert!(e.to_string().contains("line 6"), "{e}");
        let e = parse_map("type octile\nheight 3\nwidth 4\nmap\n.@@.\n").unwrap_err();
        assert!(e.to_string().contains("after 1 of 3"), "{e}");
        let e = parse_map("type grid\n").unwrap_err();
        assert!(e.to_string().contains("octile"), "{e}");
        let e = parse_map("type octile\nheight -1\n").unwrap_err();
        assert!(e.to_string().contains("height"), "{e}");
        let e = parse_scen("version 1\n0\tm\t4\t3\t0\t0\t3\n").unwrap_err();
        assert!(e.to_string().contains("line 2"), "{e}");
    }

    #[test]
    fn parses_scen() {
        let p = parse_scen("version 1\n3\tmaps/a.map\t4\t3\t0\t1\t3\t2\t3.41421\n").unwrap();
        assert_eq!(p.len(), 1);
        assert_eq!(p[0].start, Cell::new(0, 1));
        assert_eq!(p[0].goal, Cell::new(3, 2));
        assert_eq!(p[0].bucket, 3);
        assert!((p[0].optimal - 3.41421).abs() < 1e-12);
    }
}
