//! Room on a SQLite store's filesystem: the free space below which new data
//! (experiments, worlds, maps) is refused and readiness fails, before SQLite's
//! own writes start failing with `database or disk is full`.
//!
//! Why a watermark and not only the failures: on a full disk some writes still
//! succeed (an update in place fits in pages SQLite already has), so a failure
//! that clears on the next commit says "ready" while nothing new can be kept.
//! Elasticsearch's flood stage and Kubernetes' eviction thresholds judge the
//! free space itself; so does this.

use super::{Result, Store, StoreError};
use std::path::PathBuf;

/// How much free space a SQLite store's filesystem must keep.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum MinFree {
    /// The smaller of [`MinFree::AUTO_BYTES`] and [`MinFree::AUTO_PERCENT`] of
    /// the filesystem: room for SQLite's write-ahead log to reach its
    /// checkpoint (1000 pages, 4 MiB) and be copied into the database file,
    /// eight times over, with the headroom capped on a small filesystem as
    /// Elasticsearch caps its flood stage (95% used).
    Auto,
    /// At least this many bytes free.
    Bytes(u64),
    /// At least this percentage of the filesystem free.
    Percent(f64),
}

impl MinFree {
    /// The absolute part of [`MinFree::Auto`].
    pub const AUTO_BYTES: u64 = 64 * 1024 * 1024;
    /// The relative part of [`MinFree::Auto`].
    pub const AUTO_PERCENT: f64 = 5.0;

    /// The bytes to keep free on a filesystem of `total` bytes.
    pub fn bytes(self, total: u64) -> u64 {
        let percent = |p: f64| (total as f64 * p / 100.0).ceil() as u64;
        match self {
            MinFree::Auto => Self::AUTO_BYTES.min(percent(Self::AUTO_PERCENT)),
            MinFree::Bytes(b) => b,
            MinFree::Percent(p) => percent(p),
        }
    }
}

impl std::str::FromStr for MinFree {
    type Err = String;

    /// `auto`, a size (`0`, `500000`, `512KiB`, `64MiB`, `2GiB`, also `KB`,
    /// `MB`, `GB` in powers of ten) or a percentage of the filesystem (`5%`).
    fn from_str(s: &str) -> std::result::Result<Self, String> {
        let s = s.trim();
        let bad = || {
            format!(
                "{s:?} is not a free-space minimum: give auto, a size (e.g. 64MiB, 1GB, \
                 1048576) or a percentage of the filesystem (e.g. 5%)"
            )
        };
        if s.eq_ignore_ascii_case("auto") {
            return Ok(MinFree::Auto);
        }
        if let Some(p) = s.strip_suffix('%') {
            let p: f64 = p.trim().parse().map_err(|_| bad())?;
            if !(0.0..=100.0).contains(&p) {
                return Err(format!("{s:?}: a percentage is from 0 to 100"));
            }
            return Ok(MinFree::Percent(p));
        }
        let digits = s.find(|c: char| !c.is_ascii_digit()).unwrap_or(s.len());
        let (number, unit) = s.split_at(digits);
        let number: u64 = number.parse().map_err(|_| bad())?;
        let scale: u64 = match unit.trim().to_ascii_lowercase().as_str() {
            "" | "b" => 1,
            "kb" => 1_000,
            "mb" => 1_000_000,
            "gb" => 1_000_000_000,
            "kib" => 1 << 10,
            "mib" => 1 << 20,
            "gib" => 1 << 30,
            _ => return Err(bad()),
        };
        number
            .checked_mul(scale)
            .map(MinFree::Bytes)
            .ok_or_else(|| format!("{s:?} is too large"))
    }
}

/// A SQLite store's filesystem and the space it must keep.
#[derive(Clone, Debug)]
pub(super) struct Room {
    /// The directory of the database file (its WAL and shared-memory files
    /// live beside it).
    pub(super) dir: PathBuf,
    pub(super) min_free: MinFree,
}

/// What the filesystem has free, and what it must keep.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct FreeSpace {
    /// Bytes an unprivileged writer may still use.
    pub free: u64,
    /// The filesystem's size in bytes.
    pub total: u64,
    /// The bytes that must stay free.
    pub min_free: u64,
}

impl Store {
    /// Sets the space a SQLite file store's filesystem must keep free (see
    /// [`MinFree`]); a memory store or PostgreSQL is not watched (PostgreSQL's
    /// disk is the server's: its write failures count instead).
    pub fn with_min_free(mut self, min_free: MinFree) -> Store {
        if let Some(room) = &mut self.room {
            std::sync::Arc::make_mut(room).min_free = min_free;
        }
        self
    }

    /// The free space of a SQLite file store's filesystem, or None (not a
    /// file store, or the filesystem cannot be asked).
    pub fn free_space(&self) -> Option<FreeSpace> {
        let room = self.room.as_ref()?;
        match rustix::fs::statvfs(&room.dir) {
            Ok(s) => {
                let total = s.f_blocks.saturating_mul(s.f_frsize);
                Some(FreeSpace {
                    free: s.f_bavail.saturating_mul(s.f_frsize),
                    total,
                    min_free: room.min_free.bytes(total),
                })
            }
            Err(e) => {
                tracing::debug!(dir = %room.dir.display(), error = %e, "statvfs failed");
                None
            }
        }
    }

    /// Refuses new data while the filesystem has less free than it must keep.
    pub(super) fn room_for_new_data(&self) -> Result<()> {
        match (self.room.as_ref(), self.free_space()) {
            (Some(room), Some(space)) if space.free < space.min_free => Err(StoreError::Full {
                dir: room.dir.display().to_string(),
                free: space.free,
                min_free: space.min_free,
            }),
            _ => Ok(()),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::MinFree;

    #[test]
    fn minimums_parse_as_written_and_auto_is_capped_on_small_filesystems() {
        assert_eq!("auto".parse(), Ok(MinFree::Auto));
        assert_eq!("64MiB".parse(), Ok(MinFree::Bytes(64 << 20)));
        assert_eq!("1 GB".parse(), Ok(MinFree::Bytes(1_000_000_000)));
        assert_eq!("0".parse(), Ok(MinFree::Bytes(0)));
        assert_eq!("5%".parse(), Ok(MinFree::Percent(5.0)));
        for bad in [
            "",
            "lots",
            "-1",
            "5 parsecs",
            "120%",
            "99999999999999999999GiB",
        ] {
            let e = bad.parse::<MinFree>().unwrap_err();
            assert!(e.contains(&format!("{bad:?}")), "{e}");
        }
        // 3 MB: 5% (150 KB); 1 TB: 64 MiB.
        assert_eq!(MinFree::Auto.bytes(3_000_000), 150_000);
        assert_eq!(MinFree::Auto.bytes(1 << 40), 64 << 20);
        assert_eq!(MinFree::Percent(10.0).bytes(1000), 100);
    }
}
