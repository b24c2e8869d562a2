//! The robot's map of the world, built only from its scans.
//!
//! A log-odds occupancy grid over the world's bounds (unknown cells start at 0 and
//! count as free for planning, the freespace assumption of D* Lite). Derived from
//! it, incrementally:
//!
//! * the **planning grid**: a cell is blocked when it lies within the inflation
//!   radius (footprint + safety margin) of an occupied cell;
//! * the **lethal** zone: within the footprint radius of an occupied cell, where
//!   the robot's centre must never go.
//!
//! Both are kept as per-cell counts of nearby occupied cells, so a cell that turns
//! free again is undone exactly. Every change to the planning grid is appended to a
//! change log that incremental planners (D* Lite) read from their own cursor.

use super::lidar::Scan;
use super::SimConfig;
use crate::geometry::{ceil_i64, dist, floor_i64, Point};
use crate::grid::{Cell, Grid};
use crate::world::Bounds;

/// The robot's map.
#[derive(Clone, Debug)]
pub struct KnownMap {
    planning: Grid,
    log_odds: Vec<f32>,
    occupied: Vec<bool>,
    inflation: Vec<u16>,
    lethal: Vec<u16>,
    /// Per cell [`FREE`], [`INFLATED`] or [`LETHAL`], derived from the two counts:
    /// one byte for the line-of-sight walk to read.
    zone: Vec<u8>,
    inflate_offsets: Vec<(i32, i32)>,
    lethal_offsets: Vec<(i32, i32)>,
    changes: Vec<(Cell, bool)>,
    /// 1 where a cell is at the free clamp (so a miss cannot change it), else 0:
    /// lets the scan fill skip settled free space eight cells at a time.
    settled: Vec<u8>,
    /// Scratch reused across scans: the scan polygon's row crossings, its
    /// vertices and their first rows, the cells beams end in and their
    /// `settled` flags.
    crossings: Vec<Vec<f64>>,
    poly: Vec<Point>,
    first_rows: Vec<i64>,
    hits: Vec<usize>,
    saved: Vec<u8>,
    occupied_count: usize,
    hit: f32,
    miss: f32,
    threshold: f32,
    clamp: f32,
    range_max: f64,
}

/// `zone` values: free, inflated only, lethal.
const FREE: u8 = 0;
const INFLATED: u8 = 1;
const LETHAL: u8 = 2;

fn zone_of(inflation: u16, lethal: u16) -> u8 {
    if lethal > 0 {
        LETHAL
    } else if inflation > 0 {
        INFLATED
    } else {
        FREE
    }
}

fn disc_offsets(radius: f64, res: f64) -> Vec<(i32, i32)> {
    // Not grid::within_radius, on purpose: a cell of this map is occupied when a
    // LiDAR return fell anywhere in it, so the obstacle may reach half a cell past
    // the centre and the disc grows by half a cell to cover the whole cell (an
    // occupancy map's cell is the obstacle, centre to centre). Kept in metres as
    // it always was: the same radius in cells differs at a few boundary radii
    // (22 of 10,000 tried), which would move the published results.
    let r = radius + 0.5 * res;
    let n = (r / res).ceil() as i32;
    let mut out = vec![];
    for dy in -n..=n {
        for dx in -n..=n {
            if f64::from(dx).hypot(f64::from(dy)) * res <= r {
                out.push((dx, dy));
            }
        }
    }
    out
}

impl KnownMap {
    /// An empty (all unknown) map over `bounds`.
    pub fn new(bounds: &Bounds, cfg: &SimConfig) -> KnownMap {
        let res = cfg.map_resolution;
        let [ew, eh] = bounds.extent();
        let (w, h) = (
            (ew / res).ceil().max(1.0) as usize,
            (eh / res).ceil().max(1.0) as usize,
        );
        let n = w * h;
        KnownMap {
            planning: Grid::from_blocked(w, h, vec![false; n], bounds.min, res),
            log_odds: vec![0.0; n],
            occupied: vec![false; n],
            inflation: vec![0; n],
            lethal: vec![0; n],
            zone: vec![FREE; n],
            inflate_offsets: disc_offsets(cfg.inflation_radius(), res),
            lethal_offsets: disc_offsets(cfg.footprint, res),
            changes: vec![],
            settled: vec![0; n],
            crossings: vec![],
            poly: vec![],
            first_rows: vec![],
            hits: vec![],
            saved: vec![],
            occupied_count: 0,
            hit: cfg.log_odds_hit,
            miss: cfg.log_odds_miss,
            threshold: cfg.log_odds_occupied,
            clamp: cfg.log_odds_clamp,
            range_max: cfg.range_max,
        }
    }

    /// The inflated planning grid (blocked = too close to a known obstacle).
    pub fn planning(&self) -> &Grid {
        &self.planning
    }

    /// The log-odds of the cell holding `p` (0: never seen), if `p` is on the map.
    pub fn log_odds_at(&self, p: Point) -> Option<f32> {
        let g = &self.planning;
        g.cell_at(p).map(|c| self.log_odds[g.index(c)])
    }

    /// Per cell, row-major as the planning grid: its log-odds (0: never seen).
    pub fn log_odds(&self) -> &[f32] {
        &self.log_odds
    }

    /// Per cell, row-major as the planning grid: whether it is believed occupied.
    pub fn occupied_mask(&self) -> &[bool] {
        &self.occupied
    }

    /// Number of cells currently believed occupied.
    pub fn occupied_count(&self) -> usize {
        self.occupied_count
    }

    /// Every planning-grid change so far, in order: `(cell, now blocked)`.
    pub fn changes_since(&self, cursor: usize) -> &[(Cell, bool)] {
        &self.changes[cursor.min(self.changes.len())..]
    }

    /// Length of the change log (a cursor for [`changes_since`](Self::changes_since)).
    pub fn change_count(&self) -> usize {
        self.changes.len()
    }

    fn set_occupied(&mut self, i: usize, occ: bool) {
        if self.occupied[i] == occ {
            return;
        }
        self.occupied[i] = occ;
        if occ {
            self.occupied_count += 1;
        } else {
            self.occupied_count -= 1;
        }
        let (w, h) = (self.planning.width() as i32, self.planning.height() as i32);
        let c = self.planning.cell(i);
        let (cx, cy) = (c.x as i32, c.y as i32);
        for k in 0..self.inflate_offsets.len() {
            let (dx, dy) = self.inflate_offsets[k];
            let (x, y) = (cx + dx, cy + dy);
            if x < 0 || y < 0 || x >= w || y >= h {
                continue;
            }
            let j = (y * w + x) as usize;
            let before = self.inflation[j] > 0;
            if occ {
                self.inflation[j] += 1;
            } else {
                self.inflation[j] -= 1;
            }
            let after = self.inflation[j] > 0;
            self.zone[j] = zone_of(self.inflation[j], self.lethal[j]);
            if before != after {
                let cell = Cell::new(x as u32, y as u32);
                self.planning.set_blocked(cell, after);
                self.changes.push((cell, after));
            }
        }
        for k in 0..self.lethal_offsets.len() {
            let (dx, dy) = self.lethal_offsets[k];
            let (x, y) = (cx + dx, cy + dy);
            if x < 0 || y < 0 || x >= w || y >= h {
                continue;
            }
            let j = (y * w + x) as usize;
            if occ {
                self.lethal[j] += 1;
            } else {
                self.lethal[j] -= 1;
            }
            self.zone[j] = zone_of(self.inflation[j], self.lethal[j]);
        }
    }

    #[inline]
    fn update_cell(&mut self, i: usize, delta: f32) {
        let l = (self.log_odds[i] + delta).clamp(-self.clamp, self.clamp);
        self.log_odds[i] = l;
        self.settled[i] = u8::from(l <= -self.clamp);
        let occ = l > self.threshold;
        if self.occupied[i] != occ {
            self.set_occupied(i, occ);
        }
    }

    /// Folds one scan into the map, once per cell per scan (as OctoMap does): each
    /// cell a beam ends in becomes more likely occupied; each other cell inside the
    /// scan's free region becomes more likely free. The free region is the polygon
    /// through the beam end points (a beam with no return ends at the maximum range,
    /// an invalid one at the sensor), star-shaped around the sensor, and is filled by
    /// scanlines over cell centres; that visits each cell once where tracing every
    /// beam would visit the cells near the sensor many times over. Returns whether
    /// the planning grid changed.
    pub fn integrate(&mut self, scan: &Scan) -> bool {
        let before = self.changes.len();
        let g = &self.planning;
        let res = g.resolution();
        let o = g.origin();
        let (w, h) = (g.width() as i64, g.height() as i64);
        let mut hits = std::mem::take(&mut self.hits);
        let mut poly = std::mem::take(&mut self.poly);
        let mut saved = std::mem::take(&mut self.saved);
        hits.clear();
        poly.clear();
        // End points in cell units.
        for (i, r) in scan.ranges.iter().enumerate() {
            let d = scan.directions[i];
            let len = match r {
                Some(r) => *r,
                None => self.range_max,
            };
            let end = [scan.origin[0] + d[0] * len, scan.origin[1] + d[1] * len];
            poly.push([(end[0] - o[0]) / res, (end[1] - o[1]) / res]);
            if matches!(r, Some(r) if *r > 0.0) {
                if let Some(c) = g.cell_at(end) {
                    hits.push(g.index(c));
                }
            }
        }
        if !scan.full_circle {
            // A fan: the swept region is closed through the sensor.
            poly.push([(scan.origin[0] - o[0]) / res, (scan.origin[1] - o[1]) / res]);
        }
        // Each hit cell is updated once per scan, however many beams end in it.
        hits.sort_unstable();
        hits.dedup();
        // Row crossings of every edge, at cell-centre heights (half-open in y, so a
        // vertex on a row is counted once).
        // Each vertex's first row at or above it, once (every edge meets two).
        let mut first_rows = std::mem::take(&mut self.first_rows);
        first_rows.clear();
        first_rows.extend(poly.iter().map(|p| ceil_i64(p[1] - 0.5)));
        let (mut row_lo, mut row_hi) = (i64::MAX, i64::MIN);
        for (p, &first) in poly.iter().zip(&first_rows) {
            row_lo = row_lo.min(first);
            row_hi = row_hi.max(floor_i64(p[1] - 0.5));
        }
        let row_lo = row_lo.max(0);
        let row_hi = row_hi.min(h - 1);
        if row_lo <= row_hi {
            let rows = (row_hi - row_lo + 1) as usize;
            let mut crossings = std::mem::take(&mut self.crossings);
            if crossings.len() < rows {
                crossings.resize(rows, Vec::new());
            }
            crossings.iter_mut().take(rows).for_each(Vec::clear);
            for k in 0..poly.len() {
                let next = (k + 1) % poly.len();
                let (a, b) = (poly[k], poly[next]);
                if a[1] == b[1] {
                    continue;
                }
                let ((lo, lo_row), (hi, hi_row)) = if a[1] < b[1] {
                    ((a, first_rows[k]), (b, first_rows[next]))
                } else {
                    ((b, first_rows[next]), (a, first_rows[k]))
                };
                let first = lo_row.max(row_lo);
                let last = (hi_row - 1).min(row_hi);
                let slope = (hi[0] - lo[0]) / (hi[1] - lo[1]);
                for row in first..=last {
                    let yc = row as f64 + 0.5;
                    crossings[(row - row_lo) as usize].push(lo[0] + (yc - lo[1]) * slope);
                }
            }
            // The spans of a simple polygon do not overlap, so each cell is met
            // once, and its miss is applied as it is met: in the order the fill
            // meets cells, as when misses were collected first (an update writes
            // only its own cell's flag, so the flags ahead read the same). Hit
            // cells get no miss: they are marked settled for the fill and
            // restored after it. Settled cells (at the free clamp; occupied cells
            // are never settled) cannot change and are skipped, eight at a time.
            saved.clear();
            saved.extend(hits.iter().map(|&j| self.settled[j]));
            for &j in &hits {
                self.settled[j] = 1;
            }
            const ALL: u64 = 0x0101_0101_0101_0101;
            let miss = self.miss;
            for (ri, xs) in crossings.iter_mut().take(rows).enumerate() {
                xs.sort_unstable_by(f64::total_cmp);
                let row = row_lo + ri as i64;
                for pair in xs.chunks_exact(2) {
                    let c0 = (ceil_i64(pair[0] - 0.5)).max(0);
                    let c1 = (ceil_i64(pair[1] - 0.5) - 1).min(w - 1);
                    if c0 > c1 {
                        continue;
                    }
                    let (start, end) = ((row * w + c0) as usize, (row * w + c1) as usize + 1);
                    let mut j = start;
                    while j + 8 <= end {
                        let word =
                            u64::from_ne_bytes(self.settled[j..j + 8].try_into().expect("8 bytes"));
                        if word != ALL {
                            for b in j..j + 8 {
                                if self.settled[b] == 0 {
                                    self.update_cell(b, miss);
                                }
                            }
                        }
                        j += 8;
                    }
                    for b in j..end {
                        if self.settled[b] == 0 {
                            self.update_cell(b, miss);
                        }
                    }
                }
            }
            self.crossings = crossings;
            for (&j, &was) in hits.iter().zip(&saved) {
                self.settled[j] = was;
            }
        }
        for &j in &hits {
            self.update_cell(j, self.hit);
        }
        self.hits = hits;
        self.poly = poly;
        self.saved = saved;
        self.first_rows = first_rows;
        self.changes.len() != before
    }

    /// Indices of the cells the segment `a`–`b` passes through, in order.
    #[cfg(test)]
    fn traverse(&self, a: Point, b: Point, out: &mut Vec<usize>) {
        self.planning.walk(a, b, |j| {
            out.push(j);
            true
        });
    }

    /// Whether the robot may drive straight from `a` to `b`: no cell on the way is
    /// lethal, and no cell is in the inflated zone except for the run of inflated
    /// cells the robot starts in (so that it can always back away from an obstacle
    /// it came close to, but never approach a new one). Off-map points are blocked.
    pub fn segment_clear(&self, a: Point, b: Point) -> bool {
        if self.planning.cell_at(a).is_none() || self.planning.cell_at(b).is_none() {
            return false;
        }
        let mut leaving = true;
        let zone = &self.zone[..];
        self.planning.walk(a, b, |i| match zone[i] {
            FREE => {
                leaving = false;
                true
            }
            INFLATED => leaving,
            _ => false,
        })
    }

    /// Distance from `p` to the nearest occupied cell's centre, searched up to
    /// `max` metres; `None` when there is none that close.
    pub fn nearest_occupied(&self, p: Point, max: f64) -> Option<f64> {
        let g = &self.planning;
        let res = g.resolution();
        let c = g.cell_at(p)?;
        let (w, h) = (g.width() as i64, g.height() as i64);
        // No farther than the map reaches, whatever `max` is.
        let n = ceil_i64(max / res).saturating_add(1).min(w.max(h));
        let mut best: Option<f64> = None;
        for dy in -n..=n {
            let y = c.y as i64 + dy;
            if y < 0 || y >= h {
                continue;
            }
            for dx in -n..=n {
                let x = c.x as i64 + dx;
                if x < 0 || x >= w || !self.occupied[(y * w + x) as usize] {
                    continue;
                }
                let d = dist(p, g.center(Cell::new(x as u32, y as u32)));
                if d <= max && best.is_none_or(|b| d < b) {
                    best = Some(d);
                }
            }
        }
        best
    }

    /// The nearest cell to `p` that is free in the planning grid, searched outward
    /// ring by ring up to `max_rings` cells away (for planning from or to a point
    /// that has ended up inside the inflated zone).
    pub fn nearest_free_cell(&self, p: Point, max_rings: u32) -> Option<Cell> {
        let g = &self.planning;
        let c = g.cell_at(p)?;
        if !g.is_blocked(c) {
            return Some(c);
        }
        let mut best: Option<(f64, Cell)> = None;
        for r in 1..=max_rings as i64 {
            for dy in -r..=r {
                for dx in -r..=r {
                    if dx.abs() != r && dy.abs() != r {
                        continue;
                    }
                    let (x, y) = (c.x as i64 + dx, c.y as i64 + dy);
                    if x < 0 || y < 0 {
                        continue;
                    }
                    let n = Cell::new(x as u32, y as u32);
                    if g.contains(n) && !g.is_blocked(n) {
                        let d = dist(p, g.center(n));
                        if best.is_none_or(|(bd, _)| d < bd) {
                            best = Some((d, n));
                        }
                    }
                }
            }
            if best.is_some() {
                return best.map(|(_, c)| c);
            }
        }
        None
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::seed::run_rng;
    use crate::sim::lidar;

    #[test]
    fn scans_reveal_boxes_and_block_segments() {
        let world = crate::world::builtin("easy").unwrap();
        let cfg = SimConfig::default();
        let mut map = KnownMap::new(&world.bounds, &cfg);
        let mut rng = run_rng(1, "easy", "test", 0);
        // Before any scan, everything is unknown and so free.
        assert!(map.segment_clear([-4.0, -2.5], [0.0, -2.5]));
        let s = lidar::Lidar::new(&world, &cfg).scan([-4.0, -3.8], 0.0, &mut rng);
        assert!(map.integrate(&s));
        assert!(map.occupied_count() > 0);
        // The box at (-2.5, -2.5) (face at x = -3) now blocks a segment through it.
        assert!(!map.segment_clear([-4.0, -2.5], [0.0, -2.5]));
        let d = map.nearest_occupied([-3.5, -2.5], 1.0).unwrap();
        assert!((d - 0.5).abs() < 0.06, "{d}");
        // The ring's inner face at y = -5 is known too.
        let d = map.nearest_occupied([-4.0, -4.5], 1.0).unwrap();
        assert!((d - 0.5).abs() < 0.06, "{d}");
        // The change log holds exactly the blocked cells.
        let blocked = map.changes_since(0).iter().filter(|(_, b)| *b).count()
            - map.changes_since(0).iter().filter(|(_, b)| !*b).count();
        assert_eq!(blocked, map.planning().blocked_count());
    }

    #[test]
    fn traversal_is_contiguous() {
        let b = Bounds {
            min: [0.0, 0.0],
            max: [1.0, 1.0],
        };
        let map = KnownMap::new(&b, &SimConfig::default());
        let mut cells = vec![];
        map.traverse([0.01, 0.02], [0.93, 0.41], &mut cells);
        for w in cells.windows(2) {
            let (a, c) = (map.planning.cell(w[0]), map.planning.cell(w[1]));
            assert_eq!(a.x.abs_diff(c.x) + a.y.abs_diff(c.y), 1);
        }
        assert_eq!(map.planning.cell(*cells.last().unwrap()), Cell::new(18, 8));
    }
}
