//! The paper's published best paths (Tables 2-4) and their solutions, typed from
//! the paper's text: the data `pathlab paper` and the tests check the paper
//! metric set against. Coordinates as printed (rounded to 0.1 m), the last point
//! repeated where the paper repeats it.

use crate::geometry::Point;

/// One published best path.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PublishedPath {
    /// The paper's table (2: Easy, 3: Medium, 4: Hard).
    pub table: u8,
    /// The world (`easy`, `medium`, `hard`).
    pub world: &'static str,
    /// The planner (`psofs`, `psoa`, `psod`).
    pub planner: &'static str,
    /// The path as printed.
    pub path: &'static [Point],
    /// The printed solution: length, smoothness, safety.
    pub solution: [f64; 3],
}

/// The nine published best paths, in the tables' order.
pub const PUBLISHED: [PublishedPath; 9] = [
    PublishedPath {
        table: 2,
        world: "easy",
        planner: "psofs",
        path: &[
            [-4.5, -4.5],
            [-1.2, -3.2],
            [2.2, 2.7],
            [3.7, 4.2],
            [3.6, 4.3],
            [4.3, 4.4],
            [4.5, 4.4],
            [4.5, 4.5],
        ],
        solution: [13.63, 0.01, 1.41],
    },
    PublishedPath {
        table: 2,
        world: "easy",
        planner: "psoa",
        path: &[
            [-4.5, -4.5],
            [-1.8, -3.3],
            [-0.0, 3.5],
            [3.3, 3.7],
            [3.8, 4.0],
            [4.0, 4.3],
            [4.3, 4.6],
            [4.4, 4.5],
            [4.5, 4.5],
        ],
        solution: [14.9, 0.05, 0.86],
    },
    PublishedPath {
        table: 2,
        world: "easy",
        planner: "psod",
        path: &[
            [-4.5, -4.5],
            [-1.2, -3.3],
            [1.6, 4.0],
            [2.3, 4.4],
            [2.6, 4.5],
            [4.5, 4.5],
            [4.5, 4.5],
        ],
        solution: [14.35, 6.19, 0.58],
    },
    PublishedPath {
        table: 3,
        world: "medium",
        planner: "psofs",
        path: &[
            [-4.5, -4.5],
            [1.2, -1.5],
            [2.1, 4.3],
            [2.8, 4.3],
            [2.9, 4.3],
            [4.0, 4.5],
            [4.4, 4.4],
            [4.5, 4.5],
        ],
        solution: [14.78, 0.11, 0.91],
    },
    PublishedPath {
        table: 3,
        world: "medium",
        planner: "psoa",
        path: &[
            [-4.5, -4.5],
            [-3.5, -0.5],
            [1.8, 3.0],
            [3.8, 4.2],
            [4.2, 4.2],
            [4.3, 4.2],
            [4.4, 4.3],
            [4.5, 4.5],
        ],
        solution: [13.67, 6.24, 1.52],
    },
    PublishedPath {
        table: 3,
        world: "medium",
        planner: "psod",
        path: &[
            [-4.5, -4.5],
            [0.2, -2.0],
            [3.2, 3.9],
            [3.3, 4.2],
            [3.7, 4.3],
            [4.2, 4.3],
            [4.4, 4.4],
            [4.5, 4.5],
        ],
        solution: [13.54, 0.08, 0.85],
    },
    PublishedPath {
        table: 4,
        world: "hard",
        planner: "psofs",
        path: &[[-4.5, -4.5], [-0.4, -2.7], [4.1, 0.2], [4.5, 4.5]],
        solution: [14.15, 0.53, 5.1],
    },
    PublishedPath {
        table: 4,
        world: "hard",
        planner: "psoa",
        path: &[
            [-4.5, -4.5],
            [-2.4, -4.2],
            [3.7, -0.5],
            [4.3, 0.5],
            [4.3, 1.9],
            [4.3, 2.2],
            [4.4, 3.7],
            [4.4, 4.2],
            [4.4, 4.4],
            [4.4, 4.5],
            [4.5, 4.5],
        ],
        solution: [14.53, 0.0, 0.2],
    },
    PublishedPath {
        table: 4,
        world: "hard",
        planner: "psod",
        path: &[
            [-4.5, -4.5],
            [1.8, -0.9],
            [4.2, 0.0],
            [4.2, 2.6],
            [4.2, 3.0],
            [4.3, 3.5],
            [4.4, 3.6],
            [4.4, 3.7],
            [4.4, 4.3],
            [4.5, 4.4],
            [4.5, 4.5],
        ],
        solution: [14.44, 0.27, 1.37],
    },
];
