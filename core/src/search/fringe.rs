//! Fringe Search (Björnsson, Enzenberger, Holte and Schaeffer, 2005).
//!
//! One list, the fringe, is walked left to right. A node whose f exceeds the current
//! limit is skipped (and its f remembered); one within the limit is expanded: each
//! child whose cached g improves is (re)inserted right after it, so it is visited in
//! the same pass, and the node leaves the list. When a pass ends the limit rises to
//! the smallest f skipped. The list is doubly linked through per-cell arrays, so
//! membership, insertion and removal are O(1), and the g / parent cache is a flat
//! array. Like IDA*, it returns an optimal path with an admissible heuristic; unlike
//! A*, it keeps no sorted open list.
//!
//! **Slack.** With octile costs, f takes values a + b√2, so nearly every pass raises
//! the limit by a sliver: on a 1000x1000 random grid the classic algorithm makes tens
//! of thousands of passes, each walking the whole fringe. `slack` lets a pass expand
//! nodes up to `limit + slack` while keeping the answer exact: the goal is accepted
//! at once if its g is within the pass's own `limit` (the classic rule; the limit is
//! the fringe's minimum f, so a lower bound on the optimum), and otherwise at the end
//! of a pass if its g is no larger than every other fringe node's f (then no cheaper
//! path can remain, as in A*'s termination argument). `slack = 0` is the classic
//! algorithm; the default, [`DEFAULT_SLACK`], trades a thin band of extra expansions
//! for far fewer passes.

use super::{check_endpoint, reconstruct, Search, SearchError, NONE};
use crate::grid::{octile, Cell, Grid};

/// The fringe: an intrusive doubly-linked list over cell indices.
struct FringeList {
    next: Vec<u32>,
    prev: Vec<u32>,
    member: Vec<bool>,
    head: u32,
}

impl FringeList {
    fn new(n: usize) -> Self {
        FringeList {
            next: vec![NONE; n],
            prev: vec![NONE; n],
            member: vec![false; n],
            head: NONE,
        }
    }

    fn push_front(&mut self, v: u32) {
        self.next[v as usize] = self.head;
        self.prev[v as usize] = NONE;
        if self.head != NONE {
            self.prev[self.head as usize] = v;
        }
        self.head = v;
        self.member[v as usize] = true;
    }

    fn insert_after(&mut self, at: u32, v: u32) {
        let nx = self.next[at as usize];
        self.next[v as usize] = nx;
        self.prev[v as usize] = at;
        if nx != NONE {
            self.prev[nx as usize] = v;
        }
        self.next[at as usize] = v;
        self.member[v as usize] = true;
    }

    fn remove(&mut self, v: u32) {
        let (p, nx) = (self.prev[v as usize], self.next[v as usize]);
        if p != NONE {
            self.next[p as usize] = nx;
        } else {
            self.head = nx;
        }
        if nx != NONE {
            self.prev[nx as usize] = p;
        }
        self.member[v as usize] = false;
    }
}

/// The default slack of [`fringe_search`], in cost units (a quarter of a straight
/// move): on the benchmarks in docs/search-benchmarks.md it removes almost every pass while adding
/// well under 1% expansions.
pub const DEFAULT_SLACK: f64 = 0.25;

/// Finds an optimal path with Fringe Search and the default slack.
pub fn fringe_search(grid: &Grid, start: Cell, goal: Cell) -> Result<Search, SearchError> {
    fringe_search_with_slack(grid, start, goal, DEFAULT_SLACK)
}

/// Fringe Search with a given slack (see the module notes; 0 is the classic
/// algorithm). The path is optimal for any finite slack >= 0; a negative or
/// non-finite slack is treated as 0.
pub fn fringe_search_with_slack(
    grid: &Grid,
    start: Cell,
    goal: Cell,
    slack: f64,
) -> Result<Search, SearchError> {
    let slack = if slack.is_finite() && slack > 0.0 {
        slack
    } else {
        0.0
    };
    let s = check_endpoint(grid, "start", start)?;
    let t = check_endpoint(grid, "goal", goal)?;
    let n = grid.width() * grid.height();
    let mut g = vec![f64::INFINITY; n];
    // f = g + h, cached when g changes, so that skipping a node costs two loads.
    let mut f_cache = vec![f64::INFINITY; n];
    let mut parent = vec![NONE; n];
    let mut fringe = FringeList::new(n);
    g[s] = 0.0;
    f_cache[s] = octile(start, goal);
    fringe.push_front(s as u32);
    let mut limit = f_cache[s];
    let mut expanded = 0;
    let mut children: Vec<(usize, Cell, f64)> = Vec::with_capacity(8);
    let done = |g: &[f64], parent: &[u32], expanded| {
        Ok(Search {
            path: Some(reconstruct(grid, parent, s, t, g[t])),
            expanded,
        })
    };
    while fringe.head != NONE {
        let mut next_limit = f64::INFINITY;
        let expand_limit = limit + slack;
        let mut node = fringe.head;
        while node != NONE {
            let u = node as usize;
            let f = f_cache[u];
            if u == t {
                if f <= limit {
                    return done(&g, &parent, expanded);
                }
                // The goal stays on the fringe, unexpanded, until the pass ends.
                node = fringe.next[u];
                continue;
            }
            if f > expand_limit {
                next_limit = next_limit.min(f);
                node = fringe.next[u];
                continue;
            }
            expanded += 1;
            children.clear();
            grid.for_each_successor(u, |v, cell, cost| children.push((v, cell, cost)));
            // Inserting each child right after `u`, last child first, leaves them in
            // their natural order at the front of the rest of this pass.
            for &(v, cell, cost) in children.iter().rev() {
                let gv = g[u] + cost;
                if gv >= g[v] {
                    continue;
                }
                if fringe.member[v] {
                    fringe.remove(v as u32);
                }
                fringe.insert_after(node, v as u32);
                g[v] = gv;
                f_cache[v] = gv + octile(cell, goal);
                parent[v] = node;
            }
            let after = fringe.next[u];
            fringe.remove(node);
            node = after;
        }
        // Every fringe node was visited after its last change, so `next_limit` is
        // the smallest f on the fringe apart from the goal's.
        if fringe.member[t] && g[t] <= next_limit {
            return done(&g, &parent, expanded);
        }
        if next_limit == f64::INFINITY {
            break;
        }
        limit = next_limit;
    }
    Ok(Search {
        path: None,
        expanded,
    })
}
