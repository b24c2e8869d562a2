//! An incremental path session: one robot, one goal, a map that changes.
//!
//! The session owns a copy of the map's values, its obstacle mask, the planning
//! grid (obstacles inflated by the robot's radius) and a D* Lite planner over that
//! grid. A pose moves the robot; a map update changes cells. Either way the
//! planning grid changes only where it must, and D* Lite repairs its previous
//! solution instead of searching again:
//!
//! * A cell that becomes an obstacle blocks every cell whose centre lies within the
//!   radius of its centre (the disc of offsets, O(r²)).
//! * A cell that stops being one may free cells of that disc; each is blocked again
//!   only if another obstacle lies within the radius of it (O(r²) each, so O(r⁴)
//!   per freed obstacle: cheap for robot-sized radii of a few cells).
//!
//! This gives exactly the grid [`Inflated::new`] computes from the updated map (the
//! same rule, [`crate::grid::within_radius`], in the same floating point).

use super::{answer, free_cell, is_obstacle, Inflated, PathAnswer, QueryError, Unknown};
use crate::geometry::Point;
use crate::grid::Cell;
use crate::occupancy::OccupancyMap;
use crate::search::DStarLite;

/// Why a map update was refused (nothing of it applied).
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum UpdateError {
    /// A change names a cell off the map.
    #[error("cells[{index}]: ({x}, {y}) is off the {width} x {height} map")]
    OffMap {
        /// Its place in the update.
        index: usize,
        /// Column.
        x: usize,
        /// Row.
        y: usize,
        /// The map's width (cells).
        width: usize,
        /// The map's height (cells).
        height: usize,
    },
    /// A change's value is not an occupancy.
    #[error("cells[{index}]: {value} is not an occupancy (0..100, or -1 unknown)")]
    NotOccupancy {
        /// Its place in the update.
        index: usize,
        /// The value.
        value: i32,
    },
}

/// A changed cell of the map: column, row (from cell (0, 0)) and its new value.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct CellChange {
    /// Column.
    pub x: usize,
    /// Row.
    pub y: usize,
    /// 0..100, or -1 for unknown (anything else is refused by name).
    pub value: i32,
}

/// One robot's planning session on a changing map.
#[derive(Clone, Debug)]
pub struct PathSession {
    values: Vec<i8>,
    obstacle: Vec<bool>,
    width: usize,
    height: usize,
    threshold: i64,
    unknown: Unknown,
    /// The radius in cells.
    radius_cells: f64,
    /// Updates done by a full rebuild (for the tests to see both ways run).
    #[cfg(test)]
    rebuilds: usize,
    /// The offsets within the radius, (0, 0) included.
    disc: Vec<(isize, isize)>,
    planner: DStarLite,
    start: Point,
    goal: Point,
}

/// How many passes over the map's cells an update may cost before a full
/// rebuild (a distance transform, a few passes itself) is done instead.
const REBUILD_PASSES: usize = 8;

/// The largest radius a session takes, in cells: a removed obstacle re-checks
/// about π r² cells against π r² offsets each (r = 32: about 10⁷ steps).
pub const MAX_SESSION_RADIUS_CELLS: f64 = 32.0;

impl PathSession {
    /// Opens a session on `map`, whose planning grid for `radius`, `threshold` and
    /// `unknown` is `inflated` (as [`Inflated::new`] made it), and plans from
    /// `start` to `goal`.
    pub fn open(
        map: &OccupancyMap,
        inflated: &Inflated,
        radius: f64,
        threshold: i64,
        unknown: Unknown,
        start: Point,
        goal: Point,
    ) -> Result<(PathSession, PathAnswer), QueryError> {
        let r = radius / map.resolution;
        if r.is_nan() || r > MAX_SESSION_RADIUS_CELLS {
            return Err(QueryError::SessionRadius {
                radius,
                cells: r,
                max: MAX_SESSION_RADIUS_CELLS,
            });
        }
        let grid = &inflated.grid;
        let s = free_cell(grid, "start", start)?;
        let t = free_cell(grid, "goal", goal)?;
        let disc = crate::grid::disc_offsets(r);
        let planner = DStarLite::new(grid.clone(), s, t)
            .expect("both endpoints were checked on the grid and free");
        let mut session = PathSession {
            values: map.data.clone(),
            obstacle: map
                .data
                .iter()
                .map(|&v| is_obstacle(v, threshold, unknown))
                .collect(),
            width: map.width,
            height: map.height,
            threshold,
            unknown,
            radius_cells: r,
            #[cfg(test)]
            rebuilds: 0,
            disc,
            planner,
            start,
            goal,
        };
        let first = session.answer()?;
        Ok((session, first))
    }

    /// The robot's position now.
    pub fn start(&self) -> Point {
        self.start
    }

    /// The current planning grid (obstacles inflated).
    pub fn grid(&self) -> &crate::grid::Grid {
        self.planner.grid()
    }

    /// The map's values now.
    pub fn values(&self) -> &[i8] {
        &self.values
    }

    /// Moves the robot to `start` and repairs the path. A position off the map or
    /// inside an inflated obstacle is refused and leaves the session as it was.
    pub fn move_to(&mut self, start: Point) -> Result<PathAnswer, QueryError> {
        let c = free_cell(self.planner.grid(), "start", start)?;
        self.planner
            .set_start(c)
            .expect("the cell was checked on the grid and free");
        self.start = start;
        self.answer()
    }

    /// Applies map changes, updates the planning grid where they reach, and repairs
    /// the path. Returns how many planning-grid cells changed and the answer. A
    /// change off the map or with a value outside -1..=100 is refused before
    /// anything is applied, naming it.
    pub fn update(
        &mut self,
        changes: &[CellChange],
    ) -> Result<(usize, Result<PathAnswer, QueryError>), UpdateError> {
        for (index, c) in changes.iter().enumerate() {
            if c.x >= self.width || c.y >= self.height {
                return Err(UpdateError::OffMap {
                    index,
                    x: c.x,
                    y: c.y,
                    width: self.width,
                    height: self.height,
                });
            }
            if !(-1..=100).contains(&c.value) {
                return Err(UpdateError::NotOccupancy {
                    index,
                    value: c.value,
                });
            }
        }
        // The net change per cell: the last value wins, and a cell toggled back
        // and forth within one message is no change (a message repeating one
        // cell 100,000 times once cost 100,000 removals).
        let mut touched: Vec<usize> = changes.iter().map(|c| c.y * self.width + c.x).collect();
        touched.sort_unstable();
        touched.dedup();
        let before: Vec<bool> = touched.iter().map(|&i| self.obstacle[i]).collect();
        for c in changes {
            // Checked above: -1..=100 fits.
            self.values[c.y * self.width + c.x] = c.value as i8;
        }
        let (mut added, mut removed) = (Vec::new(), Vec::new());
        for (&i, &was) in touched.iter().zip(&before) {
            let now = is_obstacle(self.values[i], self.threshold, self.unknown);
            self.obstacle[i] = now;
            match (was, now) {
                (false, true) => added.push((i % self.width, i / self.width)),
                (true, false) => removed.push((i % self.width, i / self.width)),
                _ => {}
            }
        }
        let cells = self.width * self.height;
        let disc = self.disc.len();
        // Incremental work: a disc of cells listed per changed obstacle, and per
        // removed one each of those re-checked against a disc. Past a pass over
        // the map in cells listed, or a few passes in steps, one distance
        // transform of the whole map is cheaper and holds less.
        let listed = (added.len() + removed.len()).saturating_mul(disc);
        let steps = listed.saturating_add(removed.len().saturating_mul(disc).saturating_mul(disc));
        let blocked = if listed > cells || steps > REBUILD_PASSES.saturating_mul(cells) {
            #[cfg(test)]
            {
                self.rebuilds += 1;
            }
            self.rebuilt()
        } else {
            self.repaired(&added, &removed)
        };
        let changed = self.planner.update_cells(&blocked);
        Ok((changed, self.answer()))
    }

    /// The planning-grid cells whose state `added` and `removed` obstacles
    /// change: cells a new obstacle reaches are blocked; cells a removed one
    /// reached are free again unless another obstacle reaches them.
    fn repaired(&self, added: &[(usize, usize)], removed: &[(usize, usize)]) -> Vec<(Cell, bool)> {
        let mut blocked: Vec<(Cell, bool)> = Vec::new();
        for &(x, y) in added {
            self.for_disc(x, y, |c| blocked.push((c, true)));
        }
        let mut freed = Vec::new();
        for &(x, y) in removed {
            self.for_disc(x, y, |c| freed.push(c));
        }
        // Each freed cell is checked once, however many removals reached it.
        freed.sort_unstable_by_key(|c| (c.y, c.x));
        freed.dedup();
        for c in freed {
            let reached = self.reached(c.x as usize, c.y as usize);
            blocked.push((c, reached));
        }
        // Later entries win: a cell both freed and reached ends up as `reached`
        // says, and `added` cells stay blocked (they reach themselves).
        blocked
    }

    /// Every planning-grid cell whose state differs from the grid of the map as
    /// it is now, from one distance transform (what [`Inflated::new`] computes).
    fn rebuilt(&self) -> Vec<(Cell, bool)> {
        let d2 = super::distance_transform(self.width, self.height, &self.obstacle);
        let grid = self.planner.grid();
        let mask = grid.blocked_mask();
        d2.iter()
            .enumerate()
            .filter_map(|(i, &d)| {
                let now = crate::grid::within_radius(d, self.radius_cells);
                (now != mask[i]).then(|| (grid.cell(i), now))
            })
            .collect()
    }

    /// Calls `f` with every grid cell within the radius of cell (x, y).
    fn for_disc(&self, x: usize, y: usize, mut f: impl FnMut(Cell)) {
        for &(dx, dy) in &self.disc {
            let (cx, cy) = (x as isize + dx, y as isize + dy);
            if cx >= 0 && cy >= 0 && (cx as usize) < self.width && (cy as usize) < self.height {
                f(Cell::new(cx as u32, cy as u32));
            }
        }
    }

    /// Whether an obstacle lies within the radius of cell (x, y).
    fn reached(&self, x: usize, y: usize) -> bool {
        let mut any = false;
        self.for_disc(x, y, |c| {
            any |= self.obstacle[c.y as usize * self.width + c.x as usize];
        });
        any
    }

    /// The repaired path from the robot to the goal, shortened.
    fn answer(&mut self) -> Result<PathAnswer, QueryError> {
        let grid = self.planner.grid();
        free_cell(grid, "start", self.start)?;
        free_cell(grid, "goal", self.goal)?;
        let found = self.planner.compute();
        answer(self.planner.grid(), self.start, self.goal, found)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::search::Algorithm;

    fn lcg(mut s: u64) -> impl FnMut(u64) -> u64 {
        move |n| {
            s = s
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (s >> 33) % n
        }
    }

    #[test]
    fn the_grid_follows_the_map_exactly_and_repairs_equal_fresh_plans() {
        let mut next = lcg(11);
        let (w, h) = (60usize, 40usize);
        let mut map = OccupancyMap {
            name: "changing".into(),
            resolution: 0.1,
            origin: [0.0, 0.0, 0.0],
            width: w,
            height: h,
            data: (0..w * h)
                .map(|_| match next(1000) {
                    0..=9 => 100,
                    10..=14 => -1,
                    15..=19 => 70,
                    _ => 0,
                })
                .collect(),
        };
        let (radius, threshold) = (0.25, 65);
        let (start, goal) = ([0.15, 0.15], [5.85, 3.85]);
        for i in [
            0,
            1,
            w,
            w + 1,
            w * h - 1,
            w * h - 2,
            w * h - 1 - w,
            w * h - 2 - w,
        ] {
            map.data[i] = 0;
        }
        // The endpoints and their surroundings clear, so that both stay free.
        for y in 0..h {
            for x in 0..w {
                if (x < 8 && y < 8) || (x >= w - 8 && y >= h - 8) {
                    map.data[y * w + x] = 0;
                }
            }
        }
        for unknown in [Unknown::Free, Unknown::Blocked] {
            let inflated = Inflated::new(&map, radius, threshold, unknown).unwrap();
            let (mut session, _) =
                PathSession::open(&map, &inflated, radius, threshold, unknown, start, goal)
                    .unwrap();
            let mut current = map.clone();
            let mut found = 0;
            for step in 0..60 {
                let n = 1 + next(6);
                let changes: Vec<CellChange> = (0..n)
                    .map(|_| {
                        let (x, y) = (next(w as u64) as usize, next(h as u64) as usize);
                        let near_end = (x < 8 && y < 8) || (x >= w - 8 && y >= h - 8);
                        let value = if near_end {
                            0
                        } else {
                            [0, 0, 0, 0, 100, -1, 70, 30][next(8) as usize]
                        };
                        CellChange { x, y, value }
                    })
                    .collect();
                for c in &changes {
                    current.data[c.y * w + c.x] = c.value as i8;
                }
                let (_, got) = session.update(&changes).unwrap();
                let fresh = Inflated::new(&current, radius, threshold, unknown).unwrap();
                assert_eq!(
                    session.grid().blocked_mask(),
                    fresh.grid.blocked_mask(),
                    "step {step}"
                );
                let want = super::super::plan(&fresh, session.start(), goal, Algorithm::AStar);
                match (got, want) {
                    (Ok(g), Ok(a)) => {
                        found += 1;
                        assert!((g.grid_length - a.grid_length).abs() < 1e-9, "step {step}");
                        assert!(g.path.windows(2).all(|p| fresh.visible(p[0], p[1])));
                    }
                    (g, a) => assert_eq!(g.map(|_| ()), a.map(|_| ()), "step {step}"),
                }
                if step % 7 == 3 {
                    // The robot moves to a free cell near its start.
                    let to = [0.15 + next(3) as f64 * 0.1, 0.15 + next(3) as f64 * 0.1];
                    if let Ok(g) = session.move_to(to) {
                        let a = super::super::plan(&fresh, to, goal, Algorithm::AStar).unwrap();
                        assert!((g.grid_length - a.grid_length).abs() < 1e-9);
                    }
                }
            }
            // The changes leave a path most of the time: the repairs are exercised.
            assert!(found >= 20, "{unknown:?}: {found} of 60 steps had a path");
            assert_eq!(session.rebuilds, 0, "small messages are repaired in place");
            // One message that rewrites half the map: rebuilt, and still the
            // grid a fresh inflation makes, with the path a fresh plan finds.
            let changes: Vec<CellChange> = (0..w * h / 2)
                .map(|_| {
                    let (x, y) = (next(w as u64) as usize, next(h as u64) as usize);
                    let near_end = (x < 8 && y < 8) || (x >= w - 8 && y >= h - 8);
                    let value = if near_end {
                        0
                    } else {
                        [0, 0, 0, 100, -1][next(5) as usize]
                    };
                    CellChange { x, y, value }
                })
                .collect();
            for c in &changes {
                current.data[c.y * w + c.x] = c.value as i8;
            }
            let (_, got) = session.update(&changes).unwrap();
            assert_eq!(session.rebuilds, 1, "{unknown:?}");
            let fresh = Inflated::new(&current, radius, threshold, unknown).unwrap();
            assert_eq!(session.grid().blocked_mask(), fresh.grid.blocked_mask());
            let want = super::super::plan(&fresh, session.start(), goal, Algorithm::AStar);
            match (got, want) {
                (Ok(g), Ok(a)) => assert!((g.grid_length - a.grid_length).abs() < 1e-9),
                (g, a) => assert_eq!(g.map(|_| ()), a.map(|_| ())),
            }
        }
    }

    #[test]
    fn a_message_repeating_cells_costs_its_net_change_not_its_length() {
        // Radius 32 cells; one message toggling one cell 200,000 times and
        // removing a block of obstacles. It once cost |disc|² (10⁷) steps per
        // removal listed: about 10¹² here.
        let (w, h) = (200usize, 200usize);
        let mut data = vec![0i8; w * h];
        for y in 90..110 {
            for x in 90..110 {
                data[y * w + x] = 100;
            }
        }
        let map = OccupancyMap {
            name: "wide".into(),
            resolution: 0.01,
            origin: [0.0, 0.0, 0.0],
            width: w,
            height: h,
            data,
        };
        let radius = 0.32;
        let inflated = Inflated::new(&map, radius, 65, Unknown::Free).unwrap();
        let (mut s, _) = PathSession::open(
            &map,
            &inflated,
            radius,
            65,
            Unknown::Free,
            [0.05, 0.05],
            [1.95, 1.95],
        )
        .unwrap();
        let mut changes: Vec<CellChange> = (0..200_000)
            .map(|i| CellChange {
                x: 100,
                y: 100,
                value: if i % 2 == 0 { 0 } else { 100 },
            })
            .collect();
        changes
            .extend((90..110).flat_map(|y| (90..100).map(move |x| CellChange { x, y, value: 0 })));
        let mut current = map.clone();
        for c in &changes {
            current.data[c.y * w + c.x] = c.value as i8;
        }
        let (_, _answer) = s.update(&changes).unwrap();
        assert_eq!(s.rebuilds, 1, "the 200 removals are cheaper as a rebuild");
        let fresh = Inflated::new(&current, radius, 65, Unknown::Free).unwrap();
        assert_eq!(s.grid().blocked_mask(), fresh.grid.blocked_mask());
    }

    #[test]
    fn bad_changes_and_poses_are_refused_and_change_nothing() {
        let map = OccupancyMap {
            name: "small".into(),
            resolution: 0.1,
            origin: [0.0, 0.0, 0.0],
            width: 10,
            height: 10,
            data: vec![0; 100],
        };
        let inflated = Inflated::new(&map, 0.1, 65, Unknown::Free).unwrap();
        let (mut s, first) = PathSession::open(
            &map,
            &inflated,
            0.1,
            65,
            Unknown::Free,
            [0.05, 0.05],
            [0.95, 0.95],
        )
        .unwrap();
        let bad = [
            CellChange {
                x: 3,
                y: 3,
                value: 100,
            },
            CellChange {
                x: 10,
                y: 0,
                value: 100,
            },
        ];
        assert_eq!(
            s.update(&bad).unwrap_err().to_string(),
            "cells[1]: (10, 0) is off the 10 x 10 map"
        );
        let worse = [CellChange {
            x: 3,
            y: 3,
            value: 101,
        }];
        assert!(s
            .update(&worse)
            .unwrap_err()
            .to_string()
            .starts_with("cells[0]: 101"));
        assert_eq!(s.values(), &map.data[..]);
        assert!(matches!(
            PathSession::open(
                &map,
                &inflated,
                3.3,
                65,
                Unknown::Free,
                [0.05, 0.05],
                [0.95, 0.95]
            ),
            Err(QueryError::SessionRadius { .. })
        ));
        assert!(matches!(
            s.move_to([2.0, 0.5]),
            Err(QueryError::OffMap { which: "start", .. })
        ));
        assert_eq!(s.start(), [0.05, 0.05]);
        let (_, again) = s.update(&[]).unwrap();
        assert_eq!(again.unwrap().grid_length, first.grid_length);
        // A wall across the map: no path, then a door, then a path again.
        let wall: Vec<CellChange> = (0..10)
            .map(|y| CellChange {
                x: 5,
                y,
                value: 100,
            })
            .collect();
        let (changed, r) = s.update(&wall).unwrap();
        assert_eq!(r.unwrap_err(), QueryError::NoPath);
        assert!(changed >= 30, "{changed}");
        let door: Vec<CellChange> = (4..7).map(|y| CellChange { x: 5, y, value: 0 }).collect();
        let (_, r) = s.update(&door).unwrap();
        assert!(r.is_ok());
    }
}
