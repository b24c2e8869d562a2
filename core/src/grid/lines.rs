//! A grid's blocked cells as bit lines, 64 cells a word, for searches that scan
//! straight runs (Jump Point Search): one plane of rows and one of columns, so a
//! run along either axis walks consecutive words.
//!
//! Each line holds `len + 2` bits: bit 0 and bit `len + 1` are blocked sentinels
//! (the grid's edge), cell `i` is bit `i + 1`, and any bits past the sentinel in the
//! last word are set too. Each plane also has a blocked sentinel line before the
//! first and after the last, so a run along the grid's border has two side lines
//! like any other (a blocked side line never forces a turn).

use super::Grid;

/// The blocked bits of a grid by rows and by columns.
#[derive(Clone, Debug)]
pub(crate) struct BlockedLines {
    rows: Plane,
    columns: Plane,
}

#[derive(Clone, Debug)]
struct Plane {
    /// Words per line.
    words: usize,
    /// `(count + 2) * words` words: sentinel line, the lines, sentinel line.
    bits: Vec<u64>,
}

impl Plane {
    /// A plane of `count` lines of `len` cells, `blocked(line, i)` saying which.
    fn new(count: usize, len: usize, blocked: impl Fn(usize, usize) -> bool) -> Plane {
        let words = (len + 2).div_ceil(64);
        let mut bits = vec![u64::MAX; (count + 2) * words];
        for line in 0..count {
            let row = &mut bits[(line + 1) * words..(line + 2) * words];
            for i in 0..len {
                if !blocked(line, i) {
                    let b = i + 1;
                    row[b / 64] &= !(1u64 << (b % 64));
                }
            }
        }
        Plane { words, bits }
    }

    /// Line `line` (-1 and `count` are the sentinel lines).
    #[inline]
    fn line(&self, line: i64) -> &[u64] {
        let start = (line + 1) as usize * self.words;
        &self.bits[start..start + self.words]
    }
}

/// What a straight run found.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Run {
    /// It reached a blocked cell or the edge first.
    Blocked,
    /// It stopped at this position along the line: the goal or a forced turn.
    Stop(i64),
}

impl BlockedLines {
    /// The lines of `grid`, or `None` when they would take more than twice the
    /// mask's bytes (a grid a few cells thin, whose column words are mostly
    /// padding).
    pub(crate) fn of(grid: &Grid) -> Option<BlockedLines> {
        Self::bytes_for(grid.width, grid.height)?;
        let (w, h) = (grid.width, grid.height);
        let mask = &grid.blocked;
        Some(BlockedLines {
            rows: Plane::new(h, w, |y, x| mask[y * w + x]),
            columns: Plane::new(w, h, |x, y| mask[y * w + x]),
        })
    }

    /// The bytes the lines of a `w` x `h` grid take, or `None` when the grid gets
    /// none (more than twice the mask's bytes, plus 64 KiB).
    pub(crate) fn bytes_for(w: usize, h: usize) -> Option<usize> {
        let words = (h + 2) * (w + 2).div_ceil(64) + (w + 2) * (h + 2).div_ceil(64);
        let bytes = words.saturating_mul(8);
        (bytes <= 2 * w * h + 65_536).then_some(bytes)
    }

    /// The run along row `y` (`horizontal`) or column `x` from position `p` (the
    /// first cell after the one the run comes from), stepping `step` (±1): the first
    /// position that is blocked (then [`Run::Blocked`]), the goal (`goal`, a
    /// position on this line, if the goal lies on it), or a cell with a forced
    /// neighbour: a side cell free whose cell behind is blocked. Equal, cell for
    /// cell, to testing each position in turn; the scan reads 64 of them a word.
    #[inline]
    pub(crate) fn run(
        &self,
        horizontal: bool,
        line: i64,
        p: i64,
        step: i64,
        goal: Option<i64>,
    ) -> Run {
        let plane = if horizontal {
            &self.rows
        } else {
            &self.columns
        };
        let main = plane.line(line);
        let (a, b) = (plane.line(line + 1), plane.line(line - 1));
        let q = (p + 1) as usize; // bit of position p
        let goal_bit = goal.map(|g| (g + 1) as usize);
        let n = main.len();
        let word_goal = |k: usize| match goal_bit {
            Some(g) if g / 64 == k => 1u64 << (g % 64),
            _ => 0,
        };
        if step > 0 {
            // Forced at bit j: side j free, side j - 1 blocked.
            let forced = |s: &[u64], k: usize| {
                let prev = if k > 0 { s[k - 1] >> 63 } else { 0 };
                !s[k] & ((s[k] << 1) | prev)
            };
            let mut k = q / 64;
            let mut keep = u64::MAX << (q % 64);
            loop {
                let blocked = main[k] & keep;
                let stop = blocked | ((forced(a, k) | forced(b, k) | word_goal(k)) & keep);
                if stop != 0 {
                    let j = stop.trailing_zeros() as usize;
                    return if blocked >> j & 1 == 1 {
                        Run::Blocked
                    } else {
                        Run::Stop((k * 64 + j) as i64 - 1)
                    };
                }
                // The sentinel bit ends every line, so some word stops the run.
                k += 1;
                keep = u64::MAX;
                debug_assert!(k < n);
            }
        } else {
            // Forced at bit j: side j free, side j + 1 blocked.
            let forced = |s: &[u64], k: usize| {
                let next = if k + 1 < n { s[k + 1] << 63 } else { 0 };
                !s[k] & ((s[k] >> 1) | next)
            };
            let mut k = q / 64;
            let mut keep = u64::MAX >> (63 - q % 64);
            loop {
                let blocked = main[k] & keep;
                let stop = blocked | ((forced(a, k) | forced(b, k) | word_goal(k)) & keep);
                if stop != 0 {
                    let j = 63 - stop.leading_zeros() as usize;
                    return if blocked >> j & 1 == 1 {
                        Run::Blocked
                    } else {
                        Run::Stop((k * 64 + j) as i64 - 1)
                    };
                }
                // Bit 0 of every line is the sentinel: word 0 always stops it.
                debug_assert!(k > 0);
                k -= 1;
                keep = u64::MAX;
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// What `bytes_for` says a grid's lines take is what they take, and a grid
    /// weighs its mask plus them.
    #[test]
    fn the_lines_weigh_what_bytes_for_says() {
        for (w, h) in [(1, 1), (63, 64), (64, 63), (130, 7), (400, 400)] {
            let g = Grid::empty(w, h);
            let lines = BlockedLines::of(&g).unwrap();
            let bytes = 8 * (lines.rows.bits.len() + lines.columns.bits.len());
            assert_eq!(BlockedLines::bytes_for(w, h), Some(bytes), "{w}x{h}");
            assert_eq!(g.cell_bytes(), w * h + bytes);
        }
        // 400 x 400: a quarter byte a cell, near enough.
        assert_eq!(BlockedLines::bytes_for(400, 400), Some(2 * 402 * 7 * 8));
        assert_eq!(Grid::empty(100_000, 1).cell_bytes(), 100_000);
    }
}
