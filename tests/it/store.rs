//! The store's queue on both backends, through the library: fair claims,
//! priorities, leases that expire and are taken again, the fencing that drops a
//! late result, attempts that run out, runs returned unstarted, and concurrent
//! claimers that never take one run twice. Each scenario runs on SQLite and on a
//! throwaway PostgreSQL cluster.

use crate::common;

use crate::common::postgres::Postgres;
use pathlab::job::ExperimentSpec;
use pathlab::store::{Claim, LeasePolicy, NewExperiment, Retry, Store};
use std::collections::HashMap;
use std::time::Duration;

/// An experiment of `n` A* runs in the built-in easy world.
fn experiment(id: &str, priority: u32, n: u32) -> NewExperiment {
    let mut spec = ExperimentSpec::new(vec!["easy".into()], vec!["astar".into()], n);
    spec.priority = priority;
    NewExperiment {
        id: id.into(),
        spec,
        worlds: vec![pathlab_core::world::builtin("easy").unwrap()],
    }
}

fn policy(batch: u32, ttl_ms: u64, max_attempts: u32) -> LeasePolicy {
    LeasePolicy {
        ttl: Duration::from_millis(ttl_ms),
        batch,
        max_attempts,
    }
}

fn record(index: u32) -> pathlab_core::run::RunRecord {
    let world = pathlab_core::world::builtin("easy").unwrap();
    let mut r = pathlab_core::run::execute(
        &world,
        "astar",
        1,
        index,
        &pathlab_core::run::Params::default(),
        None,
    )
    .unwrap();
    r.wall_ms = 0.0;
    r
}

async fn insert(s: &Store, id: &str, priority: u32, n: u32) {
    s.insert_experiment(&experiment(id, priority, n), u64::MAX)
        .await
        .unwrap()
        .unwrap();
    // Submission times are the store's, in milliseconds: keep them apart so the
    // order of submission is the order of the tie-break.
    tokio::time::sleep(Duration::from_millis(5)).await;
}

/// Round-robin across experiments, priority first, plan order within one.
async fn fair_claims(s: &Store) {
    insert(s, "big", 0, 20).await;
    insert(s, "small", 0, 4).await;
    let p = policy(2, 60_000, 3);
    let mut order = Vec::new();
    for _ in 0..4 {
        let c = s.claim("w", &p).await.unwrap();
        assert_eq!(c.len(), 2);
        assert_eq!(
            c[0].experiment_id, c[1].experiment_id,
            "a batch is one experiment's"
        );
        order.push(c[0].experiment_id.clone());
        assert!(c[0].run_index < c[1].run_index);
    }
    assert_eq!(order, ["big", "small", "big", "small"]);
    insert(s, "urgent", 7, 2).await;
    let c = s.claim("w", &p).await.unwrap();
    assert_eq!(c[0].experiment_id, "urgent", "priority goes first");
    // The small one is all claimed; the big one is left.
    let c = s.claim("w", &p).await.unwrap();
    assert_eq!((c[0].experiment_id.as_str(), c[0].run_index), ("big", 4));
}

/// A lease that is not renewed expires; the run is taken again, and the first
/// claim's late result is dropped.
async fn expired_leases_are_taken_and_fenced(s: &Store) {
    insert(s, "e", 0, 2).await;
    let short = policy(1, 300, 3);
    let first = s.claim("stopped", &short).await.unwrap().remove(0);
    assert_eq!(first.attempt, 1);
    // Renewed: nobody else gets it.
    for _ in 0..3 {
        tokio::time::sleep(Duration::from_millis(150)).await;
        assert_eq!(s.renew("stopped", short.ttl).await.unwrap(), 1);
    }
    let other = s.claim("other", &short).await.unwrap().remove(0);
    assert_ne!(other.id, first.id, "a renewed lease holds");
    assert!(s
        .finish(&other, &Ok(record(other.run_index)))
        .await
        .unwrap());
    tokio::time::sleep(Duration::from_millis(400)).await;
    let again = s.claim("other", &short).await.unwrap().remove(0);
    assert_eq!((again.id, again.attempt), (first.id, 2));
    assert_eq!(
        s.renew("stopped", short.ttl).await.unwrap(),
        0,
        "the lease is gone"
    );
    assert!(
        !s.finish(&first, &Ok(record(first.run_index)))
            .await
            .unwrap(),
        "the late result of the first attempt is dropped"
    );
    assert!(s
        .finish(&again, &Ok(record(again.run_index)))
        .await
        .unwrap());
    let row = s.experiment("e").await.unwrap().unwrap();
    assert_eq!((row.done, row.failed), (2, 0));
    assert!(row.finished_at.is_some());
    assert_eq!(s.duplicate_runs("e").await.unwrap(), 0);
    assert!(s.claim("other", &short).await.unwrap().is_empty());
}

/// Attempts run out: by lost leases of started runs, and by panics; a claim
/// that lapses before its run started spends nothing.
async fn attempts_run_out(s: &Store) {
    insert(s, "unstarted", 0, 1).await;
    let p = policy(1, 100, 2);
    // Claimed and lost three times without starting: still there to run.
    let mut last = None;
    for attempt in 1..=3 {
        let c = s.claim("w", &p).await.unwrap().remove(0);
        assert_eq!(c.attempt, attempt, "each claim is a new fencing token");
        tokio::time::sleep(Duration::from_millis(150)).await;
        last = Some(c);
    }
    let c = s.claim("w", &p).await.unwrap().remove(0);
    assert!(
        !s.start(&last.unwrap()).await.unwrap(),
        "a lapsed claim cannot start"
    );
    assert!(s.start(&c).await.unwrap());
    assert!(s.finish(&c, &Ok(record(c.run_index))).await.unwrap());

    insert(s, "dies", 0, 1).await;
    let a1 = s.claim("w", &p).await.unwrap().remove(0);
    assert!(s.start(&a1).await.unwrap());
    tokio::time::sleep(Duration::from_millis(150)).await;
    let a2 = s.claim("w", &p).await.unwrap().remove(0);
    assert_eq!((a2.id, a2.attempt), (a1.id, 2));
    assert!(s.start(&a2).await.unwrap());
    tokio::time::sleep(Duration::from_millis(150)).await;
    assert!(s.claim("w", &p).await.unwrap().is_empty());
    let row = s.experiment("dies").await.unwrap().unwrap();
    assert_eq!((row.done, row.failed), (0, 1));
    let errors = s.run_errors("dies", 5).await.unwrap();
    assert!(
        errors[0].error.contains("gave up after 2 attempts"),
        "{errors:?}"
    );

    insert(s, "panics", 0, 1).await;
    let p = policy(1, 60_000, 2);
    let b1 = s.claim("w", &p).await.unwrap().remove(0);
    assert!(s.start(&b1).await.unwrap());
    assert_eq!(s.retry(&b1, "boom", 2).await.unwrap(), Retry::Requeued);
    assert_eq!(s.retry(&b1, "boom", 2).await.unwrap(), Retry::Lost);
    let b2 = s.claim("w", &p).await.unwrap().remove(0);
    assert_eq!(b2.attempt, 2);
    assert!(s.start(&b2).await.unwrap());
    assert_eq!(s.retry(&b2, "boom again", 2).await.unwrap(), Retry::Failed);
    let errors = s.run_errors("panics", 5).await.unwrap();
    assert_eq!(errors[0].error, "gave up after 2 attempts: boom again");
    assert!(s
        .experiment("panics")
        .await
        .unwrap()
        .unwrap()
        .finished_at
        .is_some());

    // Returned unstarted: the attempt is not spent.
    insert(s, "returned", 0, 2).await;
    let batch = s.claim("w", &policy(2, 60_000, 3)).await.unwrap();
    s.release(&batch).await.unwrap();
    let again = s.claim("w", &policy(2, 60_000, 3)).await.unwrap();
    assert_eq!(again.iter().map(|c| c.attempt).collect::<Vec<_>>(), [1, 1]);
}

/// Four claimers at once on one experiment: every run claimed once, stored once.
async fn concurrent_claimers_never_share_a_run(s: &Store) {
    insert(s, "crowd", 0, 120).await;
    let tasks: Vec<_> = (0..4)
        .map(|w| {
            let s = s.clone();
            tokio::spawn(async move {
                let owner = format!("w{w}");
                let p = policy(3, 60_000, 3);
                let mut mine: Vec<Claim> = Vec::new();
                loop {
                    let batch = s.claim(&owner, &p).await.unwrap();
                    if batch.is_empty() {
                        break;
                    }
                    for c in batch {
                        assert!(s.finish(&c, &Err("not run".into())).await.unwrap());
                        mine.push(c);
                    }
                }
                mine
            })
        })
        .collect();
    let mut counts: HashMap<u32, u32> = HashMap::new();
    for t in tasks {
        for c in t.await.unwrap() {
            *counts.entry(c.run_index).or_default() += 1;
        }
    }
    assert_eq!(counts.len(), 120);
    assert!(counts.values().all(|&n| n == 1), "a run was claimed twice");
    let row = s.experiment("crowd").await.unwrap().unwrap();
    assert_eq!((row.done, row.failed), (0, 120));
    let states = s.run_states("crowd").await.unwrap();
    assert!(states
        .iter()
        .all(|r| r.state == "failed" && r.attempts == 1));
}

async fn every_scenario(db: &str) {
    for (name, scenario) in [
        ("fair_claims", 0),
        ("expired_leases", 1),
        ("attempts", 2),
        ("concurrent", 3),
    ] {
        let s = Store::open(db).await.unwrap();
        // An empty queue per scenario: drop what the previous one stored.
        wipe(db).await;
        eprintln!("{db}: {name}");
        match scenario {
            0 => fair_claims(&s).await,
            1 => expired_leases_are_taken_and_fenced(&s).await,
            2 => attempts_run_out(&s).await,
            _ => concurrent_claimers_never_share_a_run(&s).await,
        }
        s.close().await;
    }
}

/// Empties the queue tables (the store has no delete; this test reaches in).
async fn wipe(db: &str) {
    use sqlx::Connection;
    let mut c = sqlx::PgConnection::connect(db).await.unwrap();
    sqlx::query("TRUNCATE runs, experiments")
        .execute(&mut c)
        .await
        .unwrap();
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn the_queue_on_sqlite() {
    let dir = common::scratch("store-sqlite");
    for (i, name) in ["a", "b", "c", "d"].iter().enumerate() {
        // One file per scenario (a file has one owner at a time).
        let db = dir.join(format!("{name}.db"));
        let s = Store::open(db.to_str().unwrap()).await.unwrap();
        match i {
            0 => fair_claims(&s).await,
            1 => expired_leases_are_taken_and_fenced(&s).await,
            2 => attempts_run_out(&s).await,
            _ => concurrent_claimers_never_share_a_run(&s).await,
        }
        s.close().await;
    }
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn the_queue_on_postgres() {
    let Some(pg) = Postgres::start("store") else {
        return;
    };
    every_scenario(&pg.url()).await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_second_process_on_one_sqlite_file_is_refused_but_postgres_is_shared() {
    let dir = common::scratch("store-owner");
    let db = dir.join("one.db");
    let first = Store::open(db.to_str().unwrap()).await.unwrap();
    let second = Store::open(db.to_str().unwrap()).await.unwrap_err();
    assert!(
        second
            .to_string()
            .contains("in use by another pathlab process"),
        "{second}"
    );
    first.close().await;
    let Some(pg) = Postgres::start("shared") else {
        return;
    };
    let a = Store::open(&pg.url()).await.unwrap();
    let b = Store::open(&pg.url()).await.unwrap();
    insert(&a, "x", 0, 1).await;
    assert_eq!(b.experiment("x").await.unwrap().unwrap().planned, 1);
}

/// A write PostgreSQL aborts for a deadlock is tried again, not failed (the
/// transaction was rolled back, so nothing is lost or done twice). Another
/// session locks an experiment's row; the store's cancel locks the runs and
/// waits for that row; the other session then asks for one of the runs.
/// PostgreSQL breaks the cycle by aborting the cancel, whose wait began first
/// (the other session's `deadlock_timeout` is a minute), and the cancel runs
/// again once the other session commits.
#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_write_aborted_by_a_deadlock_is_tried_again_on_postgres() {
    use sqlx::Connection;
    let Some(pg) = Postgres::start("deadlock") else {
        return;
    };
    let s = Store::open(&pg.url()).await.unwrap();
    insert(&s, "d", 0, 3).await;
    let mut other = sqlx::PgConnection::connect(&pg.url()).await.unwrap();
    for sql in [
        "SET deadlock_timeout = '60s'",
        "BEGIN",
        "UPDATE experiments SET priority = priority WHERE id = 'd'",
    ] {
        sqlx::query(sql).execute(&mut other).await.unwrap();
    }
    let cancel = tokio::spawn({
        let s = s.clone();
        async move { s.cancel("d").await }
    });
    // Until the cancel holds the runs and waits for the experiment's row (the
    // only lock anyone can wait for here; pg_stat_activity's query text lags
    // behind sqlx's prepared statements, so it is not matched).
    let waiting = "SELECT COUNT(*) FROM pg_stat_activity WHERE wait_event_type = 'Lock'";
    for i in 0..500 {
        let n: i64 = sqlx::query_scalar(waiting)
            .fetch_one(&mut other)
            .await
            .unwrap();
        if n == 1 {
            break;
        }
        assert!(i < 499, "the cancel never waited for the experiment's row");
        tokio::time::sleep(Duration::from_millis(10)).await;
    }
    // Returns once PostgreSQL has aborted the cancel's first try.
    sqlx::query("UPDATE runs SET error = error WHERE experiment_id = 'd'")
        .execute(&mut other)
        .await
        .unwrap();
    sqlx::query("COMMIT").execute(&mut other).await.unwrap();
    let outcome = cancel.await.unwrap();
    assert!(
        pg.log().contains("deadlock detected"),
        "PostgreSQL saw no deadlock, so this test proved nothing:\n{}",
        pg.log()
    );
    assert_eq!(
        outcome.expect("the deadlocked cancel is tried again"),
        pathlab::store::CancelOutcome::Cancelled
    );
    assert!(s.writable(), "a deadlock is not a storage fault");
    let row = s.experiment("d").await.unwrap().unwrap();
    assert!(row.cancelled_at.is_some());
}

/// Leases are renewed while the runtime the workers run on is starved: the
/// renewer has a thread, a runtime and a PostgreSQL connection of its own. The
/// one worker thread of the pool's runtime is blocked for five lease lengths
/// while another process's claimer, on a thread of its own, keeps trying to
/// take the run; it never gets it, and the run keeps its first attempt.
#[test]
fn leases_are_renewed_while_the_workers_runtime_is_starved() {
    use pathlab::signals::{Shutdown, Signals};
    use pathlab::worker::{WorkerConfig, WorkerPool};
    let Some(pg) = Postgres::start("starved") else {
        return;
    };
    let url = pg.url();
    let lease = policy(1, 400, 3);
    let starved = tokio::runtime::Builder::new_multi_thread()
        .worker_threads(1)
        .enable_all()
        .build()
        .unwrap();
    let (store, claimed) = starved.block_on(async {
        let s = Store::open(&url).await.unwrap();
        insert(&s, "one", 0, 1).await;
        let c = s.claim("this", &lease).await.unwrap();
        assert_eq!(c.len(), 1);
        (s, c.into_iter().next().unwrap())
    });
    let (_stop, shutdown) = Shutdown::channel();
    let pool = {
        let _entered = starved.enter();
        WorkerPool::start(
            store.clone(),
            WorkerConfig {
                workers: 1,
                policy: lease.clone(),
                owner: "this".into(),
            },
            Signals::new(shutdown),
        )
    };
    let thief = std::thread::spawn({
        let (url, lease) = (url.clone(), lease.clone());
        move || {
            let rt = tokio::runtime::Builder::new_current_thread()
                .enable_all()
                .build()
                .unwrap();
            rt.block_on(async {
                let other = Store::open(&url).await.unwrap();
                let mut taken = Vec::new();
                let until = std::time::Instant::now() + Duration::from_millis(2000);
                while std::time::Instant::now() < until {
                    taken.extend(other.claim("thief", &lease).await.unwrap());
                    tokio::time::sleep(Duration::from_millis(50)).await;
                }
                taken
            })
        }
    });
    starved.block_on(async {
        // Holds the runtime's only worker thread (the workers and the main
        // pool's sockets) for the whole time the thief tries.
        tokio::spawn(async { std::thread::sleep(Duration::from_millis(2000)) })
            .await
            .unwrap();
    });
    let taken = thief.join().unwrap();
    assert!(
        taken.is_empty(),
        "the lease lapsed while the runtime was starved; another worker took {taken:?}"
    );
    starved.block_on(async {
        pool.join(tokio::time::Instant::now()).await;
        let states = store.run_states("one").await.unwrap();
        assert_eq!(states.len(), 1);
        assert_eq!(
            i64::from(states[0].attempts),
            claimed.attempt,
            "claimed once"
        );
        assert_eq!(states[0].state, "running");
    });
}
