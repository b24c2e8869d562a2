//! Helpers for tests that read the outside data in `../shared/` (docs/tests.md). Those
//! files sit beside the repository, not in it; a test that needs one says so on
//! stderr and returns early when it is absent.

use std::path::PathBuf;

#[allow(dead_code)]
pub mod postgres;

/// `../shared/data/<rel>`, if present; otherwise prints why the test is skipped.
#[allow(dead_code)]
pub fn shared_data(rel: &str) -> Option<PathBuf> {
    let p = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../shared/data")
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

/// A `pathlab serve` child process on loopback ports the OS picked, with its log.
/// Dropping it kills the process.
#[allow(dead_code)]
pub struct Server {
    child: std::process::Child,
    /// `http://127.0.0.1:PORT`.
    pub http: String,
    /// `http://127.0.0.1:PORT` of the gRPC server.
    pub grpc: String,
    /// Every log line so far.
    pub log: std::sync::Arc<std::sync::Mutex<Vec<String>>>,
}

#[allow(dead_code)]
impl Server {
    /// Starts `pathlab serve --db <db> <extra...>` and waits for its "listening" line.
    pub fn start(db: &str, extra: &[&str]) -> Server {
        let mut args = vec!["serve", "--http", "127.0.0.1:0", "--grpc", "127.0.0.1:0"];
        args.extend(["--db", db]);
        args.extend(extra);
        let (child, log, line) = spawn(&args, "listening");
        Server {
            http: logged_address(&line, "http"),
            grpc: logged_address(&line, "grpc"),
            child,
            log,
        }
    }

    /// `http://.../path`.
    pub fn url(&self, path: &str) -> String {
        format!("{}{path}", self.http)
    }

    /// The server's process id.
    pub fn pid(&self) -> u32 {
        self.child.id()
    }

    /// SIGKILL: no chance to clean up.
    pub fn kill(mut self) {
        self.child.kill().unwrap();
        self.child.wait().unwrap();
    }

    /// SIGTERM, then waits for the process to exit; returns its exit code.
    pub fn terminate(mut self) -> Option<i32> {
        unsafe {
            libc::kill(self.child.id() as i32, libc::SIGTERM);
        }
        self.child.wait().unwrap().code()
    }

    /// SIGTERM, then waits up to `limit` for the process to exit: its exit
    /// code, or Err if it was still alive then (it is killed).
    pub fn terminate_within(mut self, limit: std::time::Duration) -> Result<Option<i32>, String> {
        unsafe {
            libc::kill(self.child.id() as i32, libc::SIGTERM);
        }
        let start = std::time::Instant::now();
        while start.elapsed() < limit {
            if let Some(status) = self.child.try_wait().unwrap() {
                return Ok(status.code());
            }
            std::thread::sleep(std::time::Duration::from_millis(50));
        }
        Err(format!(
            "still running {limit:?} after SIGTERM; its log: {:?}",
            self.log.lock().unwrap()
        ))
    }

    /// Whether any log line contains `text`.
    pub fn logged(&self, text: &str) -> bool {
        self.log.lock().unwrap().iter().any(|l| l.contains(text))
    }
}

impl Drop for Server {
    fn drop(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

/// Starts `pathlab <args>` and waits for a log line containing `ready`; returns
/// the child, its log so far (kept up to date) and that line.
#[allow(clippy::type_complexity)]
pub fn spawn(
    args: &[&str],
    ready: &str,
) -> (
    std::process::Child,
    std::sync::Arc<std::sync::Mutex<Vec<String>>>,
    String,
) {
    use std::io::BufRead;
    let mut child = std::process::Command::new(env!("CARGO_BIN_EXE_pathlab"))
        .args(args)
        .env("RUST_LOG", "info")
        .env_remove("PATHLAB_TOKEN")
        .env_remove("PATHLAB_DB")
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .expect("the pathlab binary starts");
    let stderr = child.stderr.take().unwrap();
    let log = std::sync::Arc::new(std::sync::Mutex::new(Vec::new()));
    let (tx, rx) = std::sync::mpsc::channel();
    let sink = log.clone();
    let ready = ready.to_string();
    std::thread::spawn(move || {
        for line in std::io::BufReader::new(stderr).lines() {
            let Ok(line) = line else { break };
            if line.contains(&ready) {
                let _ = tx.send(line.clone());
            }
            sink.lock().unwrap().push(line);
        }
    });
    match rx.recv_timeout(std::time::Duration::from_secs(120)) {
        Ok(line) => (child, log, line),
        Err(_) => {
            let _ = child.kill();
            panic!("pathlab {args:?} did not start: {:?}", log.lock().unwrap())
        }
    }
}

/// `http://ADDR` from a log line's `name=ADDR` field.
fn logged_address(line: &str, name: &str) -> String {
    let start = line.find(&format!("{name}=")).expect("address logged") + name.len() + 1;
    let rest = &line[start..];
    let end = rest.find(' ').unwrap_or(rest.len());
    format!("http://{}", &rest[..end])
}

/// A `pathlab worker` child process; dropping it kills the process.
#[allow(dead_code)]
pub struct Worker {
    child: std::process::Child,
    /// `http://ADDR` of its metrics listener.
    pub metrics: String,
    /// Every log line so far.
    pub log: std::sync::Arc<std::sync::Mutex<Vec<String>>>,
}

#[allow(dead_code)]
impl Worker {
    /// Starts `pathlab worker --db <db> --metrics 127.0.0.1:0 <extra...>`.
    pub fn start(db: &str, extra: &[&str]) -> Worker {
        let mut args = vec!["worker", "--db", db, "--metrics", "127.0.0.1:0"];
        args.extend(extra);
        let (child, log, line) = spawn(&args, "working");
        Worker {
            metrics: logged_address(&line, "metrics"),
            child,
            log,
        }
    }

    /// The process id.
    pub fn pid(&self) -> u32 {
        self.child.id()
    }

    /// Sends `signal` (SIGSTOP, SIGCONT, SIGTERM...).
    pub fn signal(&self, signal: i32) {
        unsafe {
            libc::kill(self.child.id() as i32, signal);
        }
    }

    /// SIGKILL, and waits for the process to be gone.
    pub fn kill(mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }

    /// SIGTERM, then waits for the process to exit; returns its exit code.
    pub fn terminate(mut self) -> Option<i32> {
        self.signal(libc::SIGTERM);
        self.child.wait().unwrap().code()
    }

    /// Whether any log line contains `text`.
    pub fn logged(&self, text: &str) -> bool {
        self.log.lock().unwrap().iter().any(|l| l.contains(text))
    }
}

impl Drop for Worker {
    fn drop(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

/// Asserts that `stored` holds exactly the records of the library's run of
/// `experiment` (wall time aside; trajectories too, unless `with_trajectories`).
#[allow(dead_code)]
pub fn assert_same_as_library(
    mut stored: Vec<pathlab_core::run::RunRecord>,
    experiment: &pathlab_core::experiment::Experiment,
    with_trajectories: bool,
) {
    let mut library = experiment.run(2, |_| {}).unwrap();
    let key = |r: &pathlab_core::run::RunRecord| (r.world.clone(), r.planner.clone(), r.run_index);
    library.sort_by_key(key);
    stored.sort_by_key(key);
    for r in library.iter_mut().chain(stored.iter_mut()) {
        r.wall_ms = 0.0;
        if !with_trajectories {
            r.trajectory.clear();
        }
    }
    assert!(
        stored == library,
        "stored records differ from the library's"
    );
}

/// A fresh scratch directory for one test.
#[allow(dead_code)]
pub fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("pathlab-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// `GET url` as JSON.
#[allow(dead_code)]
pub async fn get_json(c: &reqwest::Client, url: &str) -> serde_json::Value {
    c.get(url).send().await.unwrap().json().await.unwrap()
}

/// A temp dir holding BARN's layout (`worlds/`, `path_files/`) with the
/// worlds `indices` of `shared` copied in.
#[allow(dead_code)]
pub fn barn_subset(shared: &std::path::Path, indices: &[i64], tag: &str) -> std::path::PathBuf {
    let dir = std::env::temp_dir().join(format!("pathlab-{tag}-{}", std::process::id()));
    for sub in ["worlds", "path_files"] {
        std::fs::create_dir_all(dir.join(sub)).unwrap();
    }
    for n in indices {
        for (sub, file) in [
            ("worlds", format!("world_{n}.world")),
            ("path_files", format!("path_{n}.npy")),
        ] {
            std::fs::copy(shared.join(sub).join(&file), dir.join(sub).join(&file)).unwrap();
        }
    }
    dir
}

/// BARN world `n` of `../shared/data/<set>/` (`barn` or `barn-calibration`)
/// as the benchmark imports it, with its reference path; `None` (said)
/// without it.
#[allow(dead_code)]
pub fn barn_world(set: &str, n: u32) -> Option<pathlab_core::world::World> {
    use pathlab_core::import::sdf::{import_sdf, Preset, SdfOptions};
    let dir = shared_data(set)?;
    let text = std::fs::read_to_string(dir.join(format!("worlds/world_{n}.world"))).unwrap();
    let options = SdfOptions {
        name: Some(format!("world_{n}")),
        preset: Some(Preset::Barn),
        ..Default::default()
    };
    let mut world = import_sdf(&text, &options).unwrap();
    let npy = std::fs::read(dir.join(format!("path_files/path_{n}.npy"))).unwrap();
    let cells = pathlab_core::barn::read_npy_pairs(&npy).unwrap();
    world.reference_path = pathlab_core::barn::reference_path(&cells, world.start, world.goal);
    Some(world)
}
