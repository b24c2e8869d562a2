//! Replays the fuzz corpus on stable: every kept input of every target in
//! `fuzz/` (the hand-written seeds, the corpus the fuzzers grew and minimised,
//! and each crash or hang they found, kept as a regression) goes through the
//! same target body as under cargo-fuzz (`fuzz/entry.rs`), which must return
//! without a panic.

#[path = "../../../fuzz/entry.rs"]
mod entry;

use std::path::Path;

#[test]
fn every_kept_fuzz_input_is_parsed_or_refused_without_a_panic() {
    let fuzz = Path::new(env!("CARGO_MANIFEST_DIR")).join("../fuzz");
    let mut total = 0;
    for (name, target) in entry::TARGETS {
        let mut replayed = 0;
        for kind in ["seeds", "corpus", "regressions"] {
            let dir = fuzz.join(kind).join(name);
            let Ok(entries) = std::fs::read_dir(&dir) else {
                continue;
            };
            let mut files: Vec<_> = entries.map(|e| e.unwrap().path()).collect();
            files.sort();
            for file in files {
                let data = std::fs::read(&file).unwrap();
                let ran = std::panic::catch_unwind(|| target(&data));
                assert!(ran.is_ok(), "{name}: {} panicked", file.display());
                replayed += 1;
            }
        }
        assert!(replayed > 0, "{name}: no seed or corpus input is kept");
        eprintln!("{name}: {replayed} inputs");
        total += replayed;
    }
    eprintln!("{total} inputs in all");
}
