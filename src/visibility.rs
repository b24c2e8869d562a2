//! Exact shortest paths for a disc robot among boxes: the oracle (SPEC §4).
//!
//! Every box is grown by the clearance into a rounded rectangle whose corner arcs
//! are approximated by circumscribed 64-gons (each chord touches the true arc, so a
//! path along the polygon keeps at least the clearance). The shortest path from
//! start to goal runs along a visibility graph whose nodes are start, goal and the
//! polygon vertices that lie in free space; edges are straight segments that keep
//! the clearance from every box and stay inside the bounds shrunk by it. A* over that
//! graph, with edges tested lazily as nodes are expanded, finds it.
//!
//! Vertices closer than the clearance to a second box lie in a notch of the grown
//! shapes' union, where no taut path can turn, and are dropped up front.

use crate::geometry::{dist, point_segment_distance, Point, Shape};
use crate::world::World;
use std::cmp::Reverse;
use std::collections::BinaryHeap;
use std::f64::consts::{FRAC_PI_2, PI};

/// Polygon sides per full circle for the corner arcs.
pub const ARC_SIDES: usize = 64;

const EPS: f64 = 1e-9;

fn clearance_ok(shapes: &[Shape], clearance: f64, a: Point, b: Point) -> bool {
    shapes.iter().all(|s| {
        // Cheap rejection by the circumscribed circle first.
        point_segment_distance(s.center(), a, b) - s.circumradius() >= clearance
            || s.distance_to_segment(a, b) >= clearance - EPS
    })
}

/// The candidate turning points around one grown shape.
fn shape_vertices(s: &Shape, clearance: f64, out: &mut Vec<Point>) {
    let step = 2.0 * PI / ARC_SIDES as f64;
    match s {
        Shape::Box(b) => {
            let per_quarter = ARC_SIDES / 4;
            let radius = clearance / (0.5 * step).cos();
            for (k, corner) in b.corners().iter().enumerate() {
                // Corner k's outward arc spans from the face normal before it to the
                // one after.
                let start = b.yaw + PI + k as f64 * FRAC_PI_2;
                for j in 0..=per_quarter {
                    let a = start + j as f64 * step;
                    out.push([corner[0] + radius * a.cos(), corner[1] + radius * a.sin()]);
                }
            }
        }
        Shape::Circle(c) => {
            // The grown circle, circumscribed by the same polygon as box corners.
            let radius = (c.radius + clearance) / (0.5 * step).cos();
            for j in 0..ARC_SIDES {
                let a = j as f64 * step;
                out.push([
                    c.center[0] + radius * a.cos(),
                    c.center[1] + radius * a.sin(),
                ]);
            }
        }
    }
}

/// The shortest path from `start` to `goal` keeping `clearance` (> 0) from every box
/// and from the bounds, or `None` if there is none, an endpoint is too close, or the
/// clearance is not a positive finite number. (With zero clearance a segment could
/// cross a box between two of its corners unnoticed, since distances are unsigned.)
pub fn shortest_path(
    world: &World,
    clearance: f64,
    start: Point,
    goal: Point,
) -> Option<Vec<Point>> {
    if !(clearance.is_finite() && clearance > 0.0) {
        return None;
    }
    let boxes: Vec<Shape> = world.shapes().copied().collect();
    let b = &world.bounds;
    let inside = |p: Point| b.contains(p, clearance - EPS);
    let free = |p: Point| {
        inside(p)
            && boxes
                .iter()
                .all(|bx| bx.signed_distance_to_point(p) >= clearance - EPS)
    };
    if !free(start) || !free(goal) {
        return None;
    }
    let mut nodes = vec![start, goal];
    let mut scratch = vec![];
    for (i, bx) in boxes.iter().enumerate() {
        scratch.clear();
        shape_vertices(bx, clearance, &mut scratch);
        for &p in &scratch {
            let notch = boxes
                .iter()
                .enumerate()
                .any(|(j, o)| j != i && o.signed_distance_to_point(p) < clearance + 1e-6);
            if inside(p) && !notch {
                nodes.push(p);
            }
        }
    }
    let n = nodes.len();
    let mut g = vec![f64::INFINITY; n];
    let mut parent = vec![usize::MAX; n];
    let mut closed = vec![false; n];
    let mut open = BinaryHeap::new();
    g[0] = 0.0;
    open.push(Reverse((dist(start, goal).to_bits(), 0usize)));
    while let Some(Reverse((_, u))) = open.pop() {
        if closed[u] {
            continue;
        }
        closed[u] = true;
        if u == 1 {
            let mut path = vec![goal];
            let mut i = 1;
            while i != 0 {
                i = parent[i];
                path.push(nodes[i]);
            }
            path.reverse();
            return Some(path);
        }
        for v in 0..n {
            if closed[v] {
                continue;
            }
            let gv = g[u] + dist(nodes[u], nodes[v]);
            if gv < g[v] && clearance_ok(&boxes, clearance, nodes[u], nodes[v]) {
                g[v] = gv;
                parent[v] = u;
                open.push(Reverse(((gv + dist(nodes[v], goal)).to_bits(), v)));
            }
        }
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::OrientedBox;
    use crate::metrics::path_length;
    use crate::world::Bounds;

    #[test]
    fn around_one_box() {
        let w = World {
            name: "one".into(),
            bounds: Bounds {
                min: [-5.0, -5.0],
                max: [5.0, 5.0],
            },
            start: [-3.0, 0.0],
            goal: [3.0, 0.0],
            obstacles: vec![OrientedBox::axis_aligned([0.0, 0.0], [2.0, 2.0]).into()],
            walls: vec![],
        };
        // Almost no clearance: over the corners (−1, 1) and (1, 1).
        assert!(shortest_path(&w, 0.0, w.start, w.goal).is_none());
        let p = shortest_path(&w, 1e-6, w.start, w.goal).unwrap();
        let expect = 2.0 * 5f64.sqrt() + 2.0;
        assert!((path_length(&p) - expect).abs() < 1e-5, "{p:?}");
        // With clearance the path is longer but by less than the clearance's arcs.
        let p = shortest_path(&w, 0.3, w.start, w.goal).unwrap();
        let l = path_length(&p);
        assert!(l > expect && l < expect + 0.3 * PI / 2.0 + 0.3, "{l}");
        let clear = crate::metrics::clearance(w.shapes(), &w.bounds, &p);
        assert!(clear >= 0.3 - 1e-6, "{clear}");
    }
}
