//! The BARN benchmark's rules (SPEC §5): its reference paths, stored as NumPy
//! `.npy` arrays of lattice cells, and the score of a run.
//!
//! A reference path file holds an int64 array of shape (N, 2), little-endian, C
//! order, format version 1; cell (x, y) lies at (0.15 x − 0.075 − 4.5,
//! 0.15 y + 0.075 + 5) m. The reference path is start, cells, goal as one polyline;
//! t_opt is its length at 2 m/s (BARN's Jackal), and a run scores
//! `success × t_opt / clip(t, 2 t_opt, 8 t_opt)`. Pure: bytes in, numbers out.

use crate::geometry::{dist, Point};

/// Why a `.npy` file cannot be read as a path.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum NpyError {
    /// The file is shorter than its header or data say.
    #[error("the file ends at byte {0}, before its {1} does")]
    Truncated(usize, &'static str),
    /// The first six bytes are not `\x93NUMPY`.
    #[error("bytes 0-5 are not the NumPy magic \\x93NUMPY")]
    Magic,
    /// A format version other than 1.0.
    #[error("byte 6: format version {0}.{1}; only 1.0 is read")]
    Version(u8, u8),
    /// The header dictionary is not what a path file has.
    #[error("header (bytes 10-{end}): {problem}")]
    Header {
        /// The header's last byte offset.
        end: usize,
        /// What is wrong with it.
        problem: String,
    },
    /// The data size does not match the shape.
    #[error(
        "byte {offset}: {found} data bytes for shape ({rows}, 2) of int64 ({expected} expected)"
    )]
    Size {
        /// Where the data start.
        offset: usize,
        /// Rows in the shape.
        rows: usize,
        /// Data bytes present.
        found: usize,
        /// Data bytes the shape needs.
        expected: usize,
    },
}

/// Reads an (N, 2) little-endian int64 C-order `.npy` array (format 1.0).
///
/// ```
/// let mut file = b"\x93NUMPY\x01\x00".to_vec();
/// let header = "{'descr': '<i8', 'fortran_order': False, 'shape': (1, 2), }";
/// let pad = 64 - (10 + header.len() + 1) % 64;
/// let header = format!("{header}{}\n", " ".repeat(pad % 64));
/// file.extend((header.len() as u16).to_le_bytes());
/// file.extend(header.as_bytes());
/// file.extend(7i64.to_le_bytes());
/// file.extend((-3i64).to_le_bytes());
/// assert_eq!(pathlab::barn::read_npy_pairs(&file).unwrap(), vec![[7, -3]]);
/// ```
pub fn read_npy_pairs(bytes: &[u8]) -> Result<Vec<[i64; 2]>, NpyError> {
    if bytes.len() < 10 {
        return Err(NpyError::Truncated(bytes.len(), "preamble (10 bytes)"));
    }
    if &bytes[..6] != b"\x93NUMPY" {
        return Err(NpyError::Magic);
    }
    if (bytes[6], bytes[7]) != (1, 0) {
        return Err(NpyError::Version(bytes[6], bytes[7]));
    }
    let header_len = usize::from(u16::from_le_bytes([bytes[8], bytes[9]]));
    let data_at = 10 + header_len;
    if bytes.len() < data_at {
        return Err(NpyError::Truncated(bytes.len(), "header"));
    }
    let bad = |problem: String| NpyError::Header {
        end: data_at.saturating_sub(1),
        problem,
    };
    let header = std::str::from_utf8(&bytes[10..data_at])
        .map_err(|e| bad(format!("not ASCII text: {e}")))?;
    let field = |key: &str| -> Result<&str, NpyError> {
        let at = header
            .find(&format!("'{key}':"))
            .ok_or_else(|| bad(format!("no '{key}' key in {header:?}")))?;
        Ok(header[at + key.len() + 3..].trim_start())
    };
    let descr = field("descr")?;
    if !descr.starts_with("'<i8'") {
        return Err(bad(format!(
            "descr {:?} is not '<i8' (little-endian int64)",
            descr.split(',').next().unwrap_or("")
        )));
    }
    if !field("fortran_order")?.starts_with("False") {
        return Err(bad("fortran_order is not False".into()));
    }
    let shape = field("shape")?;
    let shape = shape
        .strip_prefix('(')
        .and_then(|s| s.split(')').next())
        .ok_or_else(|| bad(format!("shape {shape:?} is not a tuple")))?;
    let dims: Vec<&str> = shape
        .split(',')
        .map(str::trim)
        .filter(|s| !s.is_empty())
        .collect();
    let rows = match dims.as_slice() {
        [rows, "2"] => rows
            .parse::<usize>()
            .map_err(|e| bad(format!("shape ({shape}): {e}")))?,
        _ => return Err(bad(format!("shape ({shape}) is not (N, 2)"))),
    };
    let data = &bytes[data_at..];
    let expected = rows
        .checked_mul(16)
        .ok_or_else(|| bad(format!("shape ({shape}) is too large")))?;
    if data.len() != expected {
        return Err(NpyError::Size {
            offset: data_at,
            rows,
            found: data.len(),
            expected,
        });
    }
    Ok(data
        .chunks_exact(16)
        .map(|c| {
            let x = i64::from_le_bytes(c[..8].try_into().expect("8 bytes"));
            let y = i64::from_le_bytes(c[8..].try_into().expect("8 bytes"));
            [x, y]
        })
        .collect())
}

/// BARN's lattice spacing (m).
pub const CELL: f64 = 0.15;

/// A lattice cell's centre in metres (SPEC §5).
pub fn cell_to_metres(cell: [i64; 2]) -> Point {
    [
        cell[0] as f64 * CELL - 0.075 - 30.0 * CELL,
        cell[1] as f64 * CELL + 0.075 + 5.0,
    ]
}

/// The reference path: start, the cells' centres, goal.
pub fn reference_path(cells: &[[i64; 2]], start: Point, goal: Point) -> Vec<Point> {
    std::iter::once(start)
        .chain(cells.iter().map(|&c| cell_to_metres(c)))
        .chain(std::iter::once(goal))
        .collect()
}

/// BARN's speed for t_opt (m/s).
pub const REFERENCE_SPEED: f64 = 2.0;

/// t_opt: the reference path's length at [`REFERENCE_SPEED`].
pub fn optimal_time(reference: &[Point]) -> f64 {
    reference.windows(2).map(|w| dist(w[0], w[1])).sum::<f64>() / REFERENCE_SPEED
}

/// A run's score: `t_opt / clip(t, 2 t_opt, 8 t_opt)` if it succeeded, else 0.
///
/// ```
/// use pathlab::barn::score;
/// assert_eq!(score(true, 10.0, 5.0), 0.5); // t = 2 t_opt: the best a run can do
/// assert_eq!(score(true, 3.0, 5.0), 0.5);  // faster still counts as 2 t_opt
/// assert_eq!(score(true, 60.0, 5.0), 0.125);
/// assert_eq!(score(false, 10.0, 5.0), 0.0);
/// ```
pub fn score(success: bool, time_s: f64, t_opt: f64) -> f64 {
    if !success || t_opt.is_nan() || t_opt <= 0.0 {
        return 0.0;
    }
    t_opt / time_s.clamp(2.0 * t_opt, 8.0 * t_opt)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn npy(header: &str, data: &[i64]) -> Vec<u8> {
        let mut file = b"\x93NUMPY\x01\x00".to_vec();
        let pad = (64 - (10 + header.len() + 1) % 64) % 64;
        let header = format!("{header}{}\n", " ".repeat(pad));
        file.extend((header.len() as u16).to_le_bytes());
        file.extend(header.as_bytes());
        for v in data {
            file.extend(v.to_le_bytes());
        }
        file
    }

    const OK: &str = "{'descr': '<i8', 'fortran_order': False, 'shape': (2, 2), }";

    #[test]
    fn reads_pairs_and_names_every_fault() {
        assert_eq!(
            read_npy_pairs(&npy(OK, &[1, 2, -3, 4])).unwrap(),
            vec![[1, 2], [-3, 4]]
        );
        let good = npy(OK, &[1, 2, -3, 4]);
        let mut wrong_magic = good.clone();
        wrong_magic[1] = b'M';
        let mut v2 = good.clone();
        v2[6] = 2;
        for (bytes, needle) in [
            (good[..5].to_vec(), "ends at byte 5"),
            (wrong_magic, "magic"),
            (v2, "version 2.0"),
            (good[..40].to_vec(), "before its header"),
            (
                good[..good.len() - 1].to_vec(),
                "31 data bytes for shape (2, 2)",
            ),
            (npy(&OK.replace("<i8", ">i8"), &[1, 2, 3, 4]), "'>i8'"),
            (npy(&OK.replace("<i8", "<f8"), &[1, 2, 3, 4]), "'<f8'"),
            (
                npy(&OK.replace("False", "True"), &[1, 2, 3, 4]),
                "fortran_order",
            ),
            (
                npy(&OK.replace("(2, 2)", "(4,)"), &[1, 2, 3, 4]),
                "not (N, 2)",
            ),
            (
                npy(&OK.replace("(2, 2)", "(2, 3)"), &[1, 2, 3, 4, 5, 6]),
                "not (N, 2)",
            ),
            (npy("{'descr': '<i8'}", &[]), "no 'fortran_order' key"),
        ] {
            let e = read_npy_pairs(&bytes).unwrap_err().to_string();
            assert!(e.contains(needle), "{needle}: {e}");
        }
    }

    #[test]
    fn cells_land_on_the_lattice() {
        assert_eq!(cell_to_metres([0, 0]), [-4.575, 5.075]);
        let p = cell_to_metres([29, 29]);
        assert!((p[0] + 0.225).abs() < 1e-12 && (p[1] - 9.425).abs() < 1e-12);
        let r = reference_path(&[[15, 0]], [-2.25, 3.0], [-2.25, 13.0]);
        assert_eq!(r.len(), 3);
        let t = optimal_time(&r);
        let expect = (dist(r[0], r[1]) + dist(r[1], r[2])) / 2.0;
        assert!((t - expect).abs() < 1e-12);
    }
}
