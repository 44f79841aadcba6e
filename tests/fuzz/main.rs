//! Native fuzzing on the stable toolchain (issue 22, item 1): five targets (`log`, `route`,
//! `fit`, `plan`, `sim`, see `targets.rs`) run by a seeded random and corpus-mutation driver
//! (`driver.rs`) with every panic caught, every number of a result checked for finiteness
//! (`finite.rs`) and every `optimal` plan checked against its limits by an independent
//! recomputation (`check.rs`).
//!
//! A plain binary (`harness = false`), so that `cargo test` runs the short pass (the committed
//! seeds of `tests/fuzz/corpus/<target>/`, then a few thousand generated inputs per target,
//! about 10 s in all) and `make fuzz` the full one (`-- --full`: ≥ 10⁶ executions). Prints
//! one JSON object per target and a total; exits 1 when any target panicked, returned a
//! non-finite number or broke a limit (inputs in `target/fuzz/failures/`).
//!
//! Options (after `--`): `--full`; `--target NAME` (repeatable); `--execs N` and
//! `--seconds S` (per target); `--seed N`; `--save-corpus DIR` (write each input with a new
//! feature there, to pick seeds from). A bare word is taken as a test filter, as libtest
//! would: only targets whose name contains it run.

mod check;
mod driver;
mod finite;
mod targets;

use std::path::{Path, PathBuf};

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let mut full = false;
    let mut only: Vec<String> = Vec::new();
    let mut execs: Option<u64> = None;
    let mut seconds: Option<f64> = None;
    let mut seed = 22u64;
    let mut save: Option<PathBuf> = None;
    let mut filters: Vec<String> = Vec::new();
    let mut it = args.iter();
    while let Some(a) = it.next() {
        let mut val = || it.next().cloned().unwrap_or_default();
        match a.as_str() {
            "--full" => full = true,
            "--target" => only.push(val()),
            "--execs" => execs = val().parse().ok(),
            "--seconds" => seconds = val().parse().ok(),
            "--seed" => seed = val().parse().unwrap_or(seed),
            "--save-corpus" => save = Some(PathBuf::from(val())),
            "--list" => return,
            "--replay" => {
                // --replay FILE: run the target named by --target on one input and print it.
                let file = val();
                let data = std::fs::read(&file).expect("replay input");
                let name = only.first().cloned().unwrap_or_default();
                let t = targets::all()
                    .into_iter()
                    .find(|t| t.name == name)
                    .expect("--target first");
                std::env::set_var("FUZZ_DEBUG", "1");
                let o = (t.run)(&data);
                println!("{o:?}");
                return;
            }
            s if s.starts_with('-') => {} // libtest flags (--nocapture, --test-threads …)
            s => filters.push(s.to_string()),
        }
    }
    driver::quiet_panics();
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let failures = root.join("target/fuzz/failures");
    let mut total = driver::Report::default();
    let mut failed = false;
    for t in targets::all() {
        if !only.is_empty() && !only.iter().any(|o| o == t.name) {
            continue;
        }
        if !filters.is_empty() && !filters.iter().any(|f| t.name.contains(f.as_str())) {
            continue;
        }
        let budget = driver::Budget {
            execs: execs.unwrap_or(if full { t.full_execs } else { t.short_execs }),
            seconds: seconds.unwrap_or(if full || execs.is_some() { 3600.0 } else { 4.0 }),
            seed,
            save_corpus: save.clone(),
        };
        let corpus = root.join("tests/fuzz/corpus").join(t.name);
        let r = driver::run(&t, &corpus, &budget, &failures);
        println!("{}", r.json(t.name));
        failed |= r.failed();
        total.execs += r.execs;
        total.seconds += r.seconds;
        total.panics += r.panics;
        total.non_finite += r.non_finite;
        total.violations += r.violations;
        total.slow += r.slow;
    }
    println!(
        "{{\"target\":\"total\",\"execs\":{},\"seconds\":{:.1},\"panics\":{},\"nonFinite\":{},\"limitViolations\":{},\"slow\":{}}}",
        total.execs, total.seconds, total.panics, total.non_finite, total.violations, total.slow
    );
    if failed {
        eprintln!("fuzz: failures found; inputs in {}", failures.display());
        std::process::exit(1);
    }
}
