//! The fuzz driver: seeded random and corpus-mutated inputs, panics caught, outcomes counted.
//!
//! A target is a `fn(&[u8]) -> Outcome` (the `cargo fuzz` / libFuzzer signature, so each
//! target runs unchanged under a coverage-guided engine where a nightly toolchain exists).
//! On stable the driver supplies the bytes: each execution takes either fresh random bytes or
//! an entry of the working corpus (the committed seeds plus every input that produced a new
//! *feature*) with one to four byte-level mutations (bit flips, interesting bytes, tokens of
//! the target's dictionary, inserted, deleted or duplicated ranges, splices with another
//! entry). A feature is a target-chosen hash of what happened (the error code, the plan
//! status, which options were taken): a crude, outcome-guided substitute for coverage.
//!
//! Every execution runs under `catch_unwind`; a panic, a non-finite number or a violated
//! limit is counted and the first input of each kind is written to `target/fuzz/failures/`.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::collections::HashSet;
use std::fmt::Write as _;
use std::panic::{self, AssertUnwindSafe};
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

/// What one execution gave.
#[derive(Debug, Default)]
pub struct Outcome {
    /// `Some(code)` for a typed error, `None` for a result.
    pub error: Option<&'static str>,
    /// A hash of what happened, for the corpus (see the module doc).
    pub feature: u64,
    /// The first non-finite number in the result, by path.
    pub non_finite: Option<String>,
    /// The first limit a plan reported `optimal` breaks, by the independent check.
    pub violation: Option<String>,
    /// Counted as `optimal` (plans) or `completed` (closed loops).
    pub success: bool,
}

impl Outcome {
    /// A typed error.
    pub fn err(e: &ecodrive::Error) -> Outcome {
        if std::env::var_os("FUZZ_DEBUG").is_some() {
            eprintln!("{}: {e}", e.code());
        }
        Outcome {
            error: Some(e.code()),
            feature: hash(e.code().as_bytes()),
            ..Outcome::default()
        }
    }

    /// Mixes `x` into the feature.
    pub fn mix(mut self, x: u64) -> Outcome {
        self.feature = self.feature.rotate_left(7) ^ x.wrapping_mul(0x9E37_79B9_7F4A_7C15);
        self
    }
}

/// FNV-1a.
pub fn hash(b: &[u8]) -> u64 {
    b.iter().fold(0xcbf2_9ce4_8422_2325, |h, &x| {
        (h ^ u64::from(x)).wrapping_mul(0x100_0000_01b3)
    })
}

/// A fuzz target.
pub struct Target {
    /// Name (also the corpus folder under `tests/fuzz/corpus/`).
    pub name: &'static str,
    /// The target.
    pub run: fn(&[u8]) -> Outcome,
    /// Executions in the full run (`make fuzz`).
    pub full_execs: u64,
    /// Executions in the short pass of `cargo test` (after the seeds).
    pub short_execs: u64,
    /// Longest random input [bytes].
    pub max_len: usize,
    /// An execution slower than this [ms] counts as a failure (`slow`): a hang-like input.
    pub slow_ms: f64,
    /// Share of executions on fresh random bytes (the rest mutate the corpus).
    pub fresh: f64,
    /// Tokens the mutator inserts.
    pub dictionary: &'static [&'static str],
}

/// How long and how to run.
pub struct Budget {
    pub execs: u64,
    pub seconds: f64,
    pub seed: u64,
    pub save_corpus: Option<PathBuf>,
}

/// Counts of one target's run.
#[derive(Debug, Default)]
pub struct Report {
    pub execs: u64,
    pub seeds: usize,
    pub seconds: f64,
    pub ok: u64,
    pub typed_errors: u64,
    pub success: u64,
    pub panics: u64,
    pub non_finite: u64,
    pub violations: u64,
    pub slow: u64,
    pub features: usize,
    pub corpus: usize,
    pub slowest_ms: f64,
    /// (class, count, first message with its input's path).
    pub failures: Vec<(String, u64, String)>,
    pub codes: Vec<(&'static str, u64)>,
}

impl Report {
    pub fn failed(&self) -> bool {
        self.panics + self.non_finite + self.violations + self.slow > 0
    }

    pub fn json(&self, name: &str) -> String {
        let mut s = String::new();
        let codes: Vec<String> = self
            .codes
            .iter()
            .map(|(c, n)| format!("\"{c}\":{n}"))
            .collect();
        let fails: Vec<String> = self
            .failures
            .iter()
            .map(|(_, n, f)| {
                let f = f.replace('\\', "\\\\").replace('"', "\\\"");
                format!("{{\"count\":{n},\"first\":\"{f}\"}}")
            })
            .collect();
        write!(
            s,
            "{{\"target\":\"{name}\",\"execs\":{},\"seeds\":{},\"seconds\":{:.2},\"execsPerSecond\":{:.0},\
             \"ok\":{},\"typedErrors\":{},\"optimalOrCompleted\":{},\"panics\":{},\"nonFinite\":{},\
             \"limitViolations\":{},\"slow\":{},\"features\":{},\"corpus\":{},\"slowestMs\":{:.1},\
             \"errorCodes\":{{{}}},\"failures\":[{}]}}",
            self.execs,
            self.seeds,
            self.seconds,
            self.execs as f64 / self.seconds.max(1e-9),
            self.ok,
            self.typed_errors,
            self.success,
            self.panics,
            self.non_finite,
            self.violations,
            self.slow,
            self.features,
            self.corpus,
            self.slowest_ms,
            codes.join(","),
            fails.join(",")
        )
        .unwrap();
        s
    }
}

thread_local! {
    static LAST_PANIC: std::cell::RefCell<String> = const { std::cell::RefCell::new(String::new()) };
}

/// Silences the default panic message (a fuzz run would print thousands) and keeps the last
/// one for the report.
pub fn quiet_panics() {
    panic::set_hook(Box::new(|info| {
        let msg = if let Some(s) = info.payload().downcast_ref::<&str>() {
            (*s).to_string()
        } else if let Some(s) = info.payload().downcast_ref::<String>() {
            s.clone()
        } else {
            "panic".into()
        };
        let loc = info
            .location()
            .map(|l| format!("{}:{}", l.file(), l.line()))
            .unwrap_or_default();
        LAST_PANIC.with(|p| *p.borrow_mut() = format!("{msg} at {loc}"));
    }));
}

/// The committed seeds of a target, sorted by name.
pub fn seeds(dir: &Path) -> Vec<Vec<u8>> {
    let mut files: Vec<PathBuf> = std::fs::read_dir(dir)
        .map(|d| d.filter_map(|e| e.ok().map(|e| e.path())).collect())
        .unwrap_or_default();
    files.sort();
    files
        .into_iter()
        .filter(|p| p.is_file())
        .filter_map(|p| std::fs::read(p).ok())
        .collect()
}

const INTERESTING: &[u8] = b"\x00\xff\x7f\x80\x01,;\t\n\r.-+eE0123456789\"{}[]<>/ ";

fn mutate(rng: &mut ChaCha8Rng, data: &mut Vec<u8>, other: &[u8], dict: &[&str], max_len: usize) {
    let rounds = rng.random_range(1..=4);
    for _ in 0..rounds {
        let len = data.len();
        match rng.random_range(0..9) {
            0 if len > 0 => {
                let i = rng.random_range(0..len);
                data[i] ^= 1 << rng.random_range(0..8);
            }
            1 if len > 0 => {
                let i = rng.random_range(0..len);
                data[i] = INTERESTING[rng.random_range(0..INTERESTING.len())];
            }
            2 if len > 0 => {
                let i = rng.random_range(0..len);
                data[i] = rng.random();
            }
            3 if !dict.is_empty() => {
                let tok = dict[rng.random_range(0..dict.len())].as_bytes();
                let i = rng.random_range(0..=len);
                data.splice(i..i, tok.iter().copied());
            }
            4 if len > 1 => {
                let a = rng.random_range(0..len);
                let b = (a + rng.random_range(1..=16.min(len - a))).min(len);
                data.drain(a..b);
            }
            5 if len > 1 => {
                let a = rng.random_range(0..len);
                let b = (a + rng.random_range(1..=64.min(len - a))).min(len);
                let piece: Vec<u8> = data[a..b].to_vec();
                let i = rng.random_range(0..=len);
                data.splice(i..i, piece);
            }
            6 if !other.is_empty() => {
                let cut = rng.random_range(0..=len);
                let from = rng.random_range(0..other.len());
                data.truncate(cut);
                data.extend_from_slice(&other[from..]);
            }
            7 => {
                let i = rng.random_range(0..=len);
                let n = rng.random_range(1..=8);
                let bytes: Vec<u8> = (0..n).map(|_| rng.random()).collect();
                data.splice(i..i, bytes);
            }
            _ if len > 0 => {
                // A run of the same byte (long numbers, deep nesting).
                let i = rng.random_range(0..len);
                let n = rng.random_range(1..=32);
                let b = data[i];
                data.splice(i..i, std::iter::repeat_n(b, n));
            }
            _ => data.push(rng.random()),
        }
    }
    data.truncate(max_len.max(8192));
}

/// Runs one target: every seed once, then `budget.execs` generated inputs (or until
/// `budget.seconds`).
pub fn run(t: &Target, corpus_dir: &Path, budget: &Budget, failure_dir: &Path) -> Report {
    let mut rng = ChaCha8Rng::seed_from_u64(budget.seed ^ hash(t.name.as_bytes()));
    let mut corpus = seeds(corpus_dir);
    let mut rep = Report {
        seeds: corpus.len(),
        ..Report::default()
    };
    let mut seen: HashSet<u64> = HashSet::new();
    let mut codes: std::collections::BTreeMap<&'static str, u64> = Default::default();
    let started = Instant::now();
    let deadline = Duration::from_secs_f64(budget.seconds);
    let seed_count = corpus.len() as u64;
    let total = seed_count + budget.execs;
    let mut i = 0u64;
    while i < total {
        if i >= seed_count && i % 64 == 0 && started.elapsed() > deadline {
            break;
        }
        let data: Vec<u8> = if i < seed_count {
            corpus[i as usize].clone()
        } else if corpus.is_empty() || rng.random_bool(t.fresh) {
            let n = rng.random_range(0..=t.max_len);
            (0..n).map(|_| rng.random()).collect()
        } else {
            let mut d = corpus[rng.random_range(0..corpus.len())].clone();
            let other = corpus[rng.random_range(0..corpus.len())].clone();
            mutate(&mut rng, &mut d, &other, t.dictionary, t.max_len);
            d
        };
        i += 1;
        let t0 = Instant::now();
        let r = panic::catch_unwind(AssertUnwindSafe(|| (t.run)(&data)));
        let ms = t0.elapsed().as_secs_f64() * 1e3;
        rep.slowest_ms = rep.slowest_ms.max(ms);
        rep.execs += 1;
        // Failures by class (the message without its numbers): a count and the first input.
        let fail = |kind: &'static str, what: String, rep: &mut Report| {
            let class: String = format!("{kind}: {what}")
                .chars()
                .filter(|c| !c.is_ascii_digit() && *c != '.' && *c != '-')
                .take(90)
                .collect();
            if let Some(e) = rep.failures.iter_mut().find(|e| e.0 == class) {
                e.1 += 1;
                return;
            }
            if rep.failures.len() >= 20 {
                return;
            }
            std::fs::create_dir_all(failure_dir).ok();
            let path = failure_dir.join(format!("{}-{kind}-{:016x}", t.name, hash(&data)));
            std::fs::write(&path, &data).ok();
            rep.failures.push((
                class,
                1,
                format!("{kind}: {what} (input {})", path.display()),
            ));
        };
        if ms > t.slow_ms {
            rep.slow += 1;
            fail(
                "slow",
                format!("{ms:.0} ms (limit {} ms)", t.slow_ms),
                &mut rep,
            );
        }
        match r {
            Err(_) => {
                rep.panics += 1;
                let msg = LAST_PANIC.with(|p| p.borrow().clone());
                fail("panic", msg, &mut rep);
            }
            Ok(o) => {
                match o.error {
                    Some(c) => {
                        rep.typed_errors += 1;
                        *codes.entry(c).or_default() += 1;
                    }
                    None => rep.ok += 1,
                }
                if o.success {
                    rep.success += 1;
                }
                if let Some(w) = o.non_finite {
                    rep.non_finite += 1;
                    fail("nonfinite", w, &mut rep);
                }
                if let Some(w) = o.violation {
                    rep.violations += 1;
                    fail("violation", w, &mut rep);
                }
                if seen.insert(o.feature) && i > seed_count && corpus.len() < 4096 {
                    if let Some(dir) = &budget.save_corpus {
                        let d = dir.join(t.name);
                        std::fs::create_dir_all(&d).ok();
                        std::fs::write(d.join(format!("{:016x}", hash(&data))), &data).ok();
                    }
                    corpus.push(data);
                }
            }
        }
    }
    rep.seconds = started.elapsed().as_secs_f64();
    rep.features = seen.len();
    rep.corpus = corpus.len();
    rep.codes = codes.into_iter().collect();
    rep
}
