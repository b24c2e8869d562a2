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

/// Finds an optimal path with Fringe Search.
pub fn fringe_search(grid: &Grid, start: Cell, goal: Cell) -> Result<Search, SearchError> {
    let s = check_endpoint(grid, "start", start)?;
    let t = check_endpoint(grid, "goal", goal)?;
    let n = grid.width() * grid.height();
    let mut g = vec![f64::INFINITY; n];
    let mut parent = vec![NONE; n];
    let mut fringe = FringeList::new(n);
    g[s] = 0.0;
    fringe.push_front(s as u32);
    let mut limit = octile(start, goal);
    let mut expanded = 0;
    let mut children: Vec<(usize, f64)> = Vec::with_capacity(8);
    while fringe.head != NONE {
        let mut next_limit = f64::INFINITY;
        let mut node = fringe.head;
        while node != NONE {
            let u = node as usize;
            let f = g[u] + octile(grid.cell(u), goal);
            if f > limit {
                next_limit = next_limit.min(f);
                node = fringe.next[u];
                continue;
            }
            if u == t {
                return Ok(Search {
                    path: Some(reconstruct(grid, &parent, s, t, g[t])),
                    expanded: expanded + 1,
                });
            }
            expanded += 1;
            children.clear();
            grid.for_each_successor(u, |v, cost| children.push((v, cost)));
            // Inserting each child right after `u`, last child first, leaves them in
            // their natural order at the front of the rest of this pass.
            for &(v, cost) in children.iter().rev() {
                let gv = g[u] + cost;
                if gv >= g[v] {
                    continue;
                }
                if fringe.member[v] {
                    fringe.remove(v as u32);
                }
                fringe.insert_after(node, v as u32);
                g[v] = gv;
                parent[v] = node;
            }
            let after = fringe.next[u];
            fringe.remove(node);
            node = after;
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
