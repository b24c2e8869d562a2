//! pathlab's statistics against scipy.stats (`tests/clients/scipy_stats.py`), on
//! a few hundred seeded samples: continuous ones (no ties), rounded ones (many
//! ties), small and large, balanced and not, and paired ones with zero
//! differences. Exact p-values must agree to 1e-9 (relative), and so must the
//! normal approximations, which are the same formulas. scipy is installed by
//! `.ci/run`; elsewhere, without it, the test says SKIPPED.

use pathlab_core::analysis::{effect, fisher, interval, mann_whitney, wilcoxon};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde_json::{json, Value};
use std::process::Command;

fn sample(rng: &mut ChaCha8Rng, n: usize, shift: f64, tied: bool) -> Vec<f64> {
    (0..n)
        .map(|_| {
            let v = shift + rng.random::<f64>() * 4.0 + rng.random::<f64>() * 4.0;
            if tied {
                v.round()
            } else {
                v
            }
        })
        .collect()
}

fn close(ours: f64, theirs: f64, what: &str) {
    let tol = 1e-9 * theirs.abs().max(1e-300);
    assert!(
        (ours - theirs).abs() <= tol || (ours - theirs).abs() <= 1e-15,
        "{what}: pathlab {ours:e}, scipy {theirs:e}"
    );
}

#[test]
fn the_statistics_match_scipy() {
    let has_scipy = Command::new("python3")
        .args(["-c", "import scipy.stats"])
        .status()
        .is_ok_and(|s| s.success());
    if !has_scipy {
        if std::env::var_os("PATHLAB_REQUIRE_TOOLS").is_some() {
            panic!("python3 with scipy is absent (.ci/run installs it)");
        }
        eprintln!("SKIPPED: python3 with scipy is absent (.ci/run installs it)");
        return;
    }
    let mut rng = ChaCha8Rng::seed_from_u64(2026);
    let sizes = [
        (2, 2),
        (3, 5),
        (5, 5),
        (4, 9),
        (8, 8),
        (7, 20),
        (9, 9),
        (12, 15),
        (20, 20),
        (30, 45),
        (6, 150),
    ];
    let mut two = Vec::new();
    for round in 0..12 {
        for &(na, nb) in &sizes {
            let tied = round % 3 == 2;
            let shift = (round % 4) as f64 * 0.7;
            two.push((
                sample(&mut rng, na, 0.0, tied),
                sample(&mut rng, nb, shift, tied),
            ));
        }
    }
    let mut paired = Vec::new();
    for round in 0..10 {
        for n in [1, 3, 6, 10, 14, 25, 50, 60, 120] {
            let tied = round % 2 == 1;
            let a = sample(&mut rng, n, 0.0, tied);
            let b: Vec<f64> = a
                .iter()
                .map(|x| {
                    let d = rng.random::<f64>() * 3.0 - 1.0 + (round % 3) as f64 * 0.3;
                    if tied {
                        x + d.round()
                    } else {
                        x + d
                    }
                })
                .collect();
            if a.iter().zip(&b).any(|(x, y)| x != y) {
                paired.push((a, b));
            }
        }
    }
    let fisher_tables: Vec<[[u64; 2]; 2]> = (0..150)
        .map(|i| {
            let n1 = rng.random_range(1..40);
            let n2 = rng.random_range(1..40);
            let a = if i % 5 == 0 {
                n1
            } else {
                rng.random_range(0..=n1)
            };
            let c = rng.random_range(0..=n2);
            [[a, n1 - a], [c, n2 - c]]
        })
        .chain([
            [[20, 0], [14, 6]],
            [[5, 5], [5, 5]],
            [[0, 10], [10, 0]],
            [[3, 1], [1, 3]],
        ])
        .collect();
    let wilson_cases: Vec<(u64, u64)> = (0..100)
        .map(|_| {
            let n = rng.random_range(1..200);
            (rng.random_range(0..=n), n)
        })
        .chain([(0, 1), (1, 1), (0, 20), (20, 20)])
        .collect();

    let ours_two: Vec<_> = two
        .iter()
        .map(|(a, b)| mann_whitney::mann_whitney(a, b).unwrap())
        .collect();
    let ours_paired: Vec<_> = paired
        .iter()
        .map(|(a, b)| wilcoxon::wilcoxon(a, b).unwrap())
        .collect();
    let input = json!({
        "two_sample": two.iter().zip(&ours_two).map(|((a, b), r)| json!({"a": a, "b": b, "exact": r.exact})).collect::<Vec<_>>(),
        "paired": paired.iter().zip(&ours_paired).map(|((a, b), r)| json!({"a": a, "b": b, "exact": r.exact})).collect::<Vec<_>>(),
        "fisher": fisher_tables,
        "wilson": wilson_cases,
    });
    let dir = std::env::temp_dir().join(format!("pathlab-scipy-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join("cases.json");
    std::fs::write(&file, input.to_string()).unwrap();
    let script = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/clients/scipy_stats.py");
    let out = Command::new("python3")
        .arg(script)
        .arg(&file)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let scipy: Value = serde_json::from_slice(&out.stdout).unwrap();
    let _ = std::fs::remove_dir_all(&dir);

    let mut exact = (0, 0);
    for (i, (((a, b), r), s)) in two
        .iter()
        .zip(&ours_two)
        .zip(scipy["two_sample"].as_array().unwrap())
        .enumerate()
    {
        let what = format!(
            "two-sample case {i} (n = {}, {}; exact {})",
            a.len(),
            b.len(),
            r.exact
        );
        close(r.u, s["u"].as_f64().unwrap(), &format!("{what}: U"));
        close(
            r.p,
            s["p"].as_f64().unwrap(),
            &format!("{what}: Mann-Whitney p"),
        );
        // Below 200 values, our choice of method is scipy's own.
        close(
            r.p,
            s["p_auto"].as_f64().unwrap(),
            &format!("{what}: scipy's default method"),
        );
        close(
            effect::a12(a, b).unwrap(),
            s["a12"].as_f64().unwrap(),
            &format!("{what}: A12"),
        );
        match (effect::hedges_g(a, b), s["hedges_g"].as_f64()) {
            (Ok(g), Some(theirs)) => close(g, theirs, &format!("{what}: Hedges' g")),
            // Zero pooled variance: scipy's formula gives NaN or ±inf; ours a
            // documented 0 (equal means) or error.
            (Ok(g), None) => assert_eq!(g, 0.0, "{what}: Hedges' g"),
            (Err(e), None) => assert!(e.to_string().contains("zero variance"), "{e}"),
            (Err(e), Some(theirs)) => panic!("{what}: Hedges' g failed ({e}), scipy {theirs}"),
        }
        if r.exact {
            exact.0 += 1;
        }
    }
    for (i, (((a, _), r), s)) in paired
        .iter()
        .zip(&ours_paired)
        .zip(scipy["paired"].as_array().unwrap())
        .enumerate()
    {
        let what = format!(
            "paired case {i} (n = {}, ranked {}; exact {})",
            a.len(),
            r.n,
            r.exact
        );
        close(r.w, s["w"].as_f64().unwrap(), &format!("{what}: W"));
        close(
            r.p,
            s["p"].as_f64().unwrap(),
            &format!("{what}: Wilcoxon p"),
        );
        if r.exact {
            exact.1 += 1;
        }
    }
    for (t, s) in fisher_tables
        .iter()
        .zip(scipy["fisher"].as_array().unwrap())
    {
        close(
            fisher::fisher_exact(*t),
            s.as_f64().unwrap(),
            &format!("Fisher {t:?}"),
        );
    }
    for ((k, n), s) in wilson_cases.iter().zip(scipy["wilson"].as_array().unwrap()) {
        let (lo, hi) = interval::wilson(*k, *n).unwrap();
        close(lo, s[0].as_f64().unwrap(), &format!("Wilson {k}/{n} low"));
        close(hi, s[1].as_f64().unwrap(), &format!("Wilson {k}/{n} high"));
    }
    eprintln!(
        "scipy {}: {} two-sample cases ({} exact), {} paired ({} exact), {} Fisher tables, {} Wilson intervals",
        scipy["scipy"], two.len(), exact.0, paired.len(), exact.1, fisher_tables.len(), wilson_cases.len()
    );
    assert!(
        exact.0 > 20 && exact.0 < two.len(),
        "both methods exercised"
    );
    assert!(
        exact.1 > 10 && exact.1 < paired.len(),
        "both methods exercised"
    );
}
