//! Helpers for tests that read the outside data in `../shared/` (docs/tests.md), which
//! sits beside the repository, not in it: a test that needs a file says so on
//! stderr and returns early when it is absent.

use std::path::PathBuf;

/// `../shared/data/<rel>` (beside the workspace root), if present; otherwise
/// prints why the test is skipped.
pub fn shared_data(rel: &str) -> Option<PathBuf> {
    let p = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../../shared/data")
        .join(rel);
    if p.exists() {
        Some(p)
    } else {
        eprintln!(
            "SKIPPED: {} is absent (outside data lives in ../shared/)",
            p.display()
        );
        None
    }
}
