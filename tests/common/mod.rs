//! Helpers for tests that read the outside data in `../shared/` (docs/tests.md). Those
//! files sit beside the repository, not in it; a test that needs one says so on
//! stderr and returns early when it is absent.

use std::path::PathBuf;

pub mod postgres;

/// `../shared/data/<rel>`, if present; otherwise prints why the test is skipped.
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
pub struct Server {
    child: std::process::Child,
    /// `http://127.0.0.1:PORT`.
    pub http: String,
    /// `http://127.0.0.1:PORT` of the gRPC server.
    pub grpc: String,
    /// Every log line so far.
    pub log: std::sync::Arc<std::sync::Mutex<Vec<String>>>,
}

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
pub struct Worker {
    child: std::process::Child,
    /// `http://ADDR` of its metrics listener.
    pub metrics: String,
    /// Every log line so far.
    pub log: std::sync::Arc<std::sync::Mutex<Vec<String>>>,
}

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
pub fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("pathlab-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// `GET url` as JSON.
pub async fn get_json(c: &reqwest::Client, url: &str) -> serde_json::Value {
    c.get(url).send().await.unwrap().json().await.unwrap()
}

/// `POST /v1/experiments` with `spec`: the new experiment's id (202, or the
/// test fails showing the answer).
pub async fn submit(c: &reqwest::Client, server: &Server, spec: serde_json::Value) -> String {
    let r = c
        .post(server.url("/v1/experiments"))
        .json(&spec)
        .send()
        .await
        .unwrap();
    let status = r.status();
    let body: serde_json::Value = r.json().await.unwrap();
    assert_eq!(status, 202, "{body}");
    body["id"].as_str().unwrap().to_string()
}

/// `GET url` as text.
pub async fn get_text(c: &reqwest::Client, url: &str) -> String {
    c.get(url).send().await.unwrap().text().await.unwrap()
}

/// The Prometheus page of the process listening at `base` (`http://ADDR`:
/// a server's HTTP address or a worker's metrics listener).
pub async fn metrics(c: &reqwest::Client, base: &str) -> String {
    get_text(c, &format!("{base}/metrics")).await
}

/// Reads `name value` off a Prometheus text page.
pub fn metric(text: &str, name: &str) -> Option<f64> {
    text.lines()
        .find(|l| l.starts_with(name) && l[name.len()..].starts_with(' '))
        .and_then(|l| l.split_whitespace().nth(1))
        .and_then(|v| v.parse().ok())
}

/// Runs `command` to its end and returns what it printed on stdout; a
/// failure shows its stderr.
pub fn output_of(command: &mut std::process::Command) -> Vec<u8> {
    let out = command
        .output()
        .unwrap_or_else(|e| panic!("{command:?} does not start: {e}"));
    assert!(
        out.status.success(),
        "{command:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    out.stdout
}

/// `pathlab <args>` run to its end: what it printed on stdout (a failure
/// shows its stderr).
pub fn pathlab_output(args: &[&str]) -> Vec<u8> {
    output_of(std::process::Command::new(env!("CARGO_BIN_EXE_pathlab")).args(args))
}

/// A 3 MB tmpfs mounted for one test (root only), unmounted on drop.
pub struct Tmpfs(pub PathBuf);

impl Tmpfs {
    /// A 3 MB tmpfs in a scratch directory, or None (said) without the right
    /// to mount one.
    pub fn mount(name: &str) -> Option<Tmpfs> {
        let mnt = scratch(name).join("mnt");
        std::fs::create_dir_all(&mnt).unwrap();
        let mounted = unsafe { libc::geteuid() } == 0
            && std::process::Command::new("mount")
                .args(["-t", "tmpfs", "-o", "size=3m", "tmpfs"])
                .arg(&mnt)
                .status()
                .is_ok_and(|s| s.success());
        if !mounted {
            // Not a missing tool but a missing privilege (root, or CAP_SYS_ADMIN
            // in a container), so not a failure even under PATHLAB_REQUIRE_TOOLS.
            eprintln!("SKIPPED: cannot mount a 3 MB tmpfs (needs root and mount rights)");
            return None;
        }
        Some(Tmpfs(mnt))
    }

    /// A server whose SQLite database lives on this filesystem, started with
    /// `--workers N`.
    pub fn server(&self, workers: &str) -> Server {
        let db = self.0.join("pathlab.db").display().to_string();
        Server::start(&db, &["--workers", workers])
    }

    /// Grows the filesystem to `size` (`64m`) in place, as an operator frees space.
    pub fn grow(&self, size: &str) {
        let grown = std::process::Command::new("mount")
            .args(["-o", &format!("remount,size={size}")])
            .arg(&self.0)
            .status()
            .unwrap();
        assert!(grown.success(), "remount {} to {size}", self.0.display());
    }
}

impl Drop for Tmpfs {
    fn drop(&mut self) {
        let _ = std::process::Command::new("umount")
            .arg("-l")
            .arg(&self.0)
            .status();
    }
}

/// A temp dir holding BARN's layout (`worlds/`, `path_files/`) with the
/// worlds `indices` of `shared` copied in.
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

/// The map the Python clients upload (`tests/clients/*.py`, "py-room"): 2 x 1 m
/// at 0.1 m, a wall across the middle column from the bottom, 7 cells high.
pub fn py_room() -> pathlab_core::occupancy::OccupancyMap {
    let mut data = vec![0i8; 200];
    for y in 0..7 {
        data[y * 20 + 10] = 100;
    }
    pathlab_core::occupancy::OccupancyMap {
        name: "py-room".into(),
        resolution: 0.1,
        origin: [-1.0, -0.5, 0.0],
        width: 20,
        height: 10,
        data,
    }
}

/// A run record's bytes (its JSON), its wall-clock time left out.
pub fn record_bytes(r: &pathlab_core::run::RunRecord) -> String {
    let mut v = serde_json::to_value(r).unwrap();
    v["wall_ms"] = 0.into();
    v.to_string()
}

/// Asserts two records are one to the byte (their wall-clock time aside),
/// saying where they part.
pub fn assert_same_record(
    a: &pathlab_core::run::RunRecord,
    b: &pathlab_core::run::RunRecord,
    what: &str,
) {
    let (a, b) = (record_bytes(a), record_bytes(b));
    if a != b {
        let at = a.bytes().zip(b.bytes()).take_while(|(x, y)| x == y).count();
        let from = at.saturating_sub(80);
        panic!(
            "{what}: the records part at byte {at}:\n{}\n{}",
            &a[from..(at + 80).min(a.len())],
            &b[from..(at + 80).min(b.len())]
        );
    }
}
