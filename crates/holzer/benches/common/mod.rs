//! The timing harness of the benches (`mod common;` in each): the median of repeated runs after a warm-up.
//!
//! A plain harness keeps the build lean; the numbers go into docs/benchmarks.md. Each bench keeps its own
//! column width, run counts and time budget, so that its printout reads as it always has.

use std::time::{Duration, Instant};

/// How one bench times its cases and prints a line for each.
pub struct Harness {
    /// Width of the case-name column.
    pub width: usize,
    /// Runs at least this many times, however long they take.
    pub min_runs: usize,
    /// Runs at most this many times.
    pub max_runs: usize,
    /// Stops starting runs after this much wall time (once `min_runs` are done).
    pub budget: Duration,
    /// Decimals of a median shown in milliseconds.
    pub ms_decimals: usize,
    /// Medians of a second or more in seconds (else in milliseconds).
    pub seconds: bool,
}

impl Harness {
    /// The heading line above the cases.
    pub fn header(&self) {
        println!("{:<w$} {:>12}", "case", "median", w = self.width);
    }

    /// Times `f`: one warm-up run, then repeated runs within the budget; prints the median.
    pub fn time(&self, name: &str, mut f: impl FnMut()) {
        f();
        let mut runs = Vec::new();
        let start = Instant::now();
        while runs.len() < self.min_runs || (start.elapsed() < self.budget && runs.len() < self.max_runs) {
            let t = Instant::now();
            f();
            runs.push(t.elapsed());
        }
        runs.sort();
        let shown = self.shown(runs[runs.len() / 2]);
        println!("{name:<w$} {shown:>12}   ({} runs)", runs.len(), w = self.width);
    }

    /// A duration for the table: microseconds below a millisecond, else milliseconds (or seconds).
    pub fn shown(&self, d: Duration) -> String {
        let s = d.as_secs_f64();
        if s < 1e-3 {
            format!("{:.1} us", s * 1e6)
        } else if self.seconds && s >= 1.0 {
            format!("{s:.3} s")
        } else {
            format!("{:.*} ms", self.ms_decimals, s * 1e3)
        }
    }
}

/// Whether a case is selected: every case without a filter word on the command line (`cargo bench -- WORD`),
/// else those whose name contains it.
/// The cases run on one thread (rayon's global pool of one), so that they compare with the single-threaded
/// history; the cases named "2 threads" install a pool of two themselves.
pub fn one_thread() {
    rayon::ThreadPoolBuilder::new().num_threads(1).build_global().expect("the first pool of the process");
}

/// A pool of `n` threads for the cases that say so.
pub fn pool(n: usize) -> rayon::ThreadPool {
    rayon::ThreadPoolBuilder::new().num_threads(n).build().expect("a thread pool")
}

pub fn selection() -> impl Fn(&str) -> bool {
    let filter: Option<String> = std::env::args().skip(1).find(|a| !a.starts_with('-'));
    move |name: &str| filter.as_deref().is_none_or(|f| name.contains(f))
}
