//! The container image's build stage, without Docker (which cannot run on these
//! machines): rebuild the first stage's build context exactly as `docker build`
//! would (the sources of its `COPY` lines, less what `.dockerignore` keeps out),
//! copy it into a scratch directory, and check that the crate compiles from it
//! with `--locked`. A file the crate reads but the image never receives (as
//! `assets/` once was) fails here.
//!
//! The check runs in the dev profile against this checkout's own `target/`
//! directory, so that it reuses the dependencies `cargo clippy --all-targets`
//! already checked, and for the image's one target (a release check would build every dependency again in CI);
//! which files are present does not depend on the profile.

use std::path::{Path, PathBuf};
use std::process::Command;

/// The instructions of the Dockerfile's first stage, continuation lines joined.
fn first_stage(dockerfile: &str) -> Vec<String> {
    let mut joined = Vec::new();
    let mut current = String::new();
    for line in dockerfile.lines() {
        let t = line.trim();
        if current.is_empty() && (t.is_empty() || t.starts_with('#')) {
            continue;
        }
        if let Some(body) = t.strip_suffix('\\') {
            current.push_str(body);
            current.push(' ');
        } else {
            current.push_str(t);
            joined.push(std::mem::take(&mut current));
        }
    }
    let mut froms = 0;
    joined
        .into_iter()
        .filter(|i| {
            if i.to_ascii_uppercase().starts_with("FROM ") {
                froms += 1;
            }
            froms == 1
        })
        .collect()
}

/// (sources, destination) of every `COPY`/`ADD` of the build context (not
/// `--from=` another stage).
fn copies(stage: &[String]) -> Vec<(Vec<String>, String)> {
    let mut out = Vec::new();
    for i in stage {
        let mut words = i.split_whitespace();
        let op = words.next().unwrap_or("").to_ascii_uppercase();
        if op != "COPY" && op != "ADD" {
            continue;
        }
        let args: Vec<&str> = words.collect();
        if args.iter().any(|a| a.starts_with("--from")) {
            continue;
        }
        let mut paths: Vec<String> = args
            .iter()
            .filter(|a| !a.starts_with("--"))
            .map(|a| a.to_string())
            .collect();
        assert!(
            paths.len() >= 2,
            "{i}: COPY needs a source and a destination"
        );
        let dest = paths.pop().unwrap();
        out.push((paths, dest));
    }
    out
}

/// Whether `.dockerignore`'s `pattern` matches `path` (relative, `/`-separated) or
/// one of its parent directories: `*` and `?` within a segment, `**` across them.
fn ignored(patterns: &[String], path: &str) -> bool {
    let segments: Vec<&str> = path.split('/').collect();
    let mut excluded = false;
    for p in patterns {
        let (negate, p) = match p.strip_prefix('!') {
            Some(rest) => (true, rest),
            None => (false, p.as_str()),
        };
        let pat: Vec<&str> = p.trim_matches('/').split('/').collect();
        let hit = (1..=segments.len()).any(|n| glob_segments(&pat, &segments[..n]));
        if hit {
            excluded = !negate;
        }
    }
    excluded
}

fn glob_segments(pat: &[&str], path: &[&str]) -> bool {
    match (pat.first(), path.first()) {
        (None, None) => true,
        (Some(&"**"), _) => {
            glob_segments(&pat[1..], path) || (!path.is_empty() && glob_segments(pat, &path[1..]))
        }
        (Some(p), Some(s)) => {
            glob(p.as_bytes(), s.as_bytes()) && glob_segments(&pat[1..], &path[1..])
        }
        _ => false,
    }
}

fn glob(p: &[u8], s: &[u8]) -> bool {
    match (p.first(), s.first()) {
        (None, None) => true,
        (Some(b'*'), _) => glob(&p[1..], s) || (!s.is_empty() && glob(p, &s[1..])),
        (Some(b'?'), Some(_)) => glob(&p[1..], &s[1..]),
        (Some(a), Some(b)) if a == b => glob(&p[1..], &s[1..]),
        _ => false,
    }
}

/// Every file under `root`, as `/`-separated paths relative to it.
fn files(root: &Path, dir: &Path, out: &mut Vec<String>) {
    for entry in std::fs::read_dir(dir).unwrap() {
        let path = entry.unwrap().path();
        let rel = path
            .strip_prefix(root)
            .unwrap()
            .to_string_lossy()
            .replace('\\', "/");
        if path.is_dir() {
            files(root, &path, out);
        } else {
            out.push(rel);
        }
    }
}

/// The context the first stage sees: relative source path -> path in the image's
/// WORKDIR.
fn image_files(repo: &Path) -> Vec<(String, String)> {
    let dockerfile = std::fs::read_to_string(repo.join("Dockerfile")).unwrap();
    let patterns: Vec<String> = std::fs::read_to_string(repo.join(".dockerignore"))
        .unwrap_or_default()
        .lines()
        .map(str::trim)
        .filter(|l| !l.is_empty() && !l.starts_with('#'))
        .map(String::from)
        .collect();
    let mut context = Vec::new();
    files(repo, repo, &mut context);
    context.retain(|f| !ignored(&patterns, f));
    let mut out = Vec::new();
    for (sources, dest) in copies(&first_stage(&dockerfile)) {
        let dest = dest.trim_end_matches('/').trim_start_matches("./");
        let into_dir = sources.len() > 1 || dest.is_empty() || dest == ".";
        for source in &sources {
            let source = source.trim_end_matches('/').trim_start_matches("./");
            for f in &context {
                let rel = if source == "." || source.is_empty() {
                    Some(f.as_str())
                } else if f == source {
                    // A single file: into the directory, or as the named file.
                    let name = f.rsplit('/').next().unwrap();
                    out.push((
                        f.clone(),
                        if into_dir || dest.is_empty() {
                            join(dest, name)
                        } else {
                            dest.to_string()
                        },
                    ));
                    None
                } else {
                    f.strip_prefix(&format!("{source}/"))
                };
                if let Some(rel) = rel {
                    out.push((f.clone(), join(dest, rel)));
                }
            }
        }
    }
    out
}

fn join(dir: &str, rel: &str) -> String {
    if dir.is_empty() || dir == "." {
        rel.to_string()
    } else {
        format!("{dir}/{rel}")
    }
}

#[test]
fn dockerignore_patterns_behave_like_dockers() {
    let p: Vec<String> = ["target", "*.db", "**/*.tmp", "docs/*", "!docs/keep.md"]
        .map(String::from)
        .to_vec();
    assert!(ignored(&p, "target/debug/pathlab"));
    assert!(ignored(&p, "pathlab.db"));
    assert!(
        !ignored(&p, "src/pathlab.db"),
        "*.db is anchored at the root"
    );
    assert!(ignored(&p, "a/b/c.tmp"));
    assert!(ignored(&p, "docs/x.md"));
    assert!(!ignored(&p, "docs/keep.md"));
    assert!(!ignored(&p, "src/main.rs"));
}

#[test]
fn the_image_build_stage_compiles_from_its_own_context() {
    let repo = PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    let image = image_files(&repo);
    assert!(
        image.iter().any(|(_, to)| to == "Cargo.toml"),
        "the build stage gets no Cargo.toml: {image:?}"
    );
    for kept_out in ["target/", ".git/"] {
        assert!(
            !image.iter().any(|(from, _)| from.starts_with(kept_out)),
            "{kept_out} is in the build context"
        );
    }
    let dir = std::env::temp_dir().join(format!("pathlab-docker-context-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    for (from, to) in &image {
        let target = dir.join(to);
        std::fs::create_dir_all(target.parent().unwrap()).unwrap();
        std::fs::copy(repo.join(from), &target).unwrap();
    }
    eprintln!("{} files in the build context", image.len());
    let out = Command::new(env!("CARGO"))
        // What the image builds (`--bin pathlab`; cargo still reads every target
        // the manifests declare, so a missing bench or test file fails too).
        .args(["check", "--locked", "--bin", "pathlab", "--quiet"])
        .current_dir(&dir)
        .env("CARGO_TARGET_DIR", repo.join("target"))
        .output()
        .expect("cargo runs");
    let _ = std::fs::remove_dir_all(&dir);
    assert!(
        out.status.success(),
        "the crate does not compile from the image's build context:\n{}",
        String::from_utf8_lossy(&out.stderr)
    );
}

/// `compose.yaml` runs the Dockerfile's image with other commands: each service's
/// `command` must be one the binary takes (clap refuses an unknown or invalid
/// argument before it reaches a trailing `--help`), the API must publish the
/// ports the image exposes, and the database must come from `PATHLAB_DB`.
#[test]
fn compose_commands_are_commands_the_binary_takes() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let compose = std::fs::read_to_string(root.join("compose.yaml")).unwrap();
    let dockerfile = std::fs::read_to_string(root.join("Dockerfile")).unwrap();
    let commands: Vec<Vec<String>> = compose
        .lines()
        .filter_map(|l| l.trim().strip_prefix("command:"))
        .map(|c| serde_json::from_str(c.trim()).expect("commands are JSON-style lists"))
        .collect();
    assert_eq!(commands.len(), 2, "api and worker");
    for command in &commands {
        let out = Command::new(env!("CARGO_BIN_EXE_pathlab"))
            .args(command)
            .arg("--help")
            .env("PATHLAB_DB", "postgres://pathlab:pathlab@db:5432/pathlab")
            .output()
            .unwrap();
        assert!(
            out.status.success(),
            "{command:?}: {}",
            String::from_utf8_lossy(&out.stderr)
        );
        let help = String::from_utf8_lossy(&out.stdout);
        assert!(help.contains("PATHLAB_DB"), "{command:?} reads PATHLAB_DB");
    }
    assert!(commands[0].iter().any(|a| a == "serve") && commands[0].contains(&"0".into()));
    assert_eq!(commands[1][0], "worker");
    assert!(dockerfile.contains("EXPOSE 8080 50051"));
    for port in ["8080", "50051"] {
        assert!(
            compose.contains(&format!("\"{port}:{port}\"")),
            "{port} published"
        );
    }
    assert!(compose.matches("PATHLAB_DB: postgres://").count() == 2);
}
