//! A mutation fuzzer for the model loader and the analyses: the bundled examples, each mutated in one to
//! three places (a number replaced by an extreme value, a line dropped, doubled or swapped, a character of a
//! string changed), go through `Study::from_toml`, the modes, the Campbell diagram, the excitation at 2000 rpm,
//! the forced response at five speeds and, where the file has one, its `[simulation]` cut to 300 steps.
//! Nothing may panic; what an accepted model gives must be finite.
//!
//! CI runs `HOLZER_FUZZ_CASES` (default 400) cases; the long run is
//! `HOLZER_FUZZ_CASES=100000 cargo test --release -p holzer --test fuzz -- --nocapture`. A failing input is
//! written to `target/fuzz-failures/` to be kept as a regression case.

use std::panic::{catch_unwind, AssertUnwindSafe};
use std::path::PathBuf;

use holzer::campbell::CampbellOptions;
use holzer::modal::ModalOptions;
use holzer::Study;

/// xorshift64*: deterministic, so a failure is reproducible from its case number.
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> u64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        self.0.wrapping_mul(0x2545_f491_4f6c_dd1d)
    }
    fn below(&mut self, n: usize) -> usize {
        (self.next() % n.max(1) as u64) as usize
    }
}

const VALUES: [&str; 12] =
    ["0", "-1", "1e300", "1e-300", "nan", "inf", "-0.0", "1e15", "3", "\"1 kg\"", "\"\"", "[1, 2]"];

fn mutate(text: &str, rng: &mut Rng) -> String {
    let mut lines: Vec<String> = text.lines().map(str::to_string).collect();
    for _ in 0..1 + rng.below(3) {
        let i = rng.below(lines.len());
        match rng.below(5) {
            0 => {
                // A value after `=` replaced.
                if let Some((key, _)) = lines[i].split_once('=') {
                    lines[i] = format!("{key}= {}", VALUES[rng.below(VALUES.len())]);
                }
            }
            1 => {
                lines.remove(i);
            }
            2 => {
                let l = lines[i].clone();
                lines.insert(i, l);
            }
            3 => {
                let j = rng.below(lines.len());
                lines.swap(i, j);
            }
            _ => {
                let mut chars: Vec<char> = lines[i].chars().collect();
                if !chars.is_empty() {
                    let k = rng.below(chars.len());
                    chars[k] = ['x', '0', '"', '#', ' ', 'é'][rng.below(6)];
                }
                lines[i] = chars.into_iter().collect();
            }
        }
        if lines.is_empty() {
            break;
        }
    }
    lines.join("\n")
}

/// Loads and analyses one text; `Err` says what went wrong.
fn run(text: &str, name: &str) -> Result<(), String> {
    let outcome = catch_unwind(AssertUnwindSafe(|| {
        let Ok(study) = Study::from_toml(text, name) else { return Ok(()) };
        if study.system().dofs() > 2000 {
            return Ok(());
        }
        let Ok(modes) = study.modes(&ModalOptions::default().modes(40)) else { return Ok(()) };
        if let Some(m) = modes.modes.iter().find(|m| !m.frequency_hz.is_finite()) {
            return Err(format!("accepted, but mode {} has frequency {}", m.index, m.frequency_hz));
        }
        let _ = study.campbell(&CampbellOptions::default());
        if let Ok(r) = study.excitation(2000.0) {
            if !r.mean_torque_nm.is_finite() || r.orders.iter().any(|o| !o.amplitude_nm.is_finite()) {
                return Err(format!("accepted, but the excitation has mean torque {}", r.mean_torque_nm));
            }
        }
        let forced = holzer::forced::ForcedOptions::default().speeds_rpm(1000.0, 3000.0, 500.0);
        if let Ok(r) = study.forced(&forced) {
            if let Some(s) = r.series.iter().find(|s| s.values.iter().any(|v| !v.is_finite())) {
                return Err(format!("accepted, but {}@{} is not finite", s.quantity, s.at));
            }
        }
        // The time domain: the file's run, cut to 300 steps.
        if let Some(spec) = &study.model().simulation {
            let short = holzer::transient::SimulateOptions::default().duration(300.0 * spec.step).step(spec.step);
            if let Ok(t) = study.simulate(&short) {
                if let Some(s) = t.series.iter().find(|s| s.values.iter().any(|v| !v.is_finite())) {
                    return Err(format!("accepted, but the trace {}@{} is not finite", s.quantity, s.at));
                }
            }
        }
        Ok(())
    }));
    outcome.unwrap_or_else(|_| Err("panicked".to_string()))
}

#[test]
fn mutated_examples_never_panic() {
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../..");
    let mut examples = Vec::new();
    for entry in std::fs::read_dir(root.join("examples")).unwrap() {
        let path = entry.unwrap().path();
        if path.extension().is_some_and(|e| e == "toml") {
            examples.push((path.display().to_string(), std::fs::read_to_string(&path).unwrap()));
        }
    }
    examples.sort();
    let cases: usize = std::env::var("HOLZER_FUZZ_CASES").ok().and_then(|v| v.parse().ok()).unwrap_or(400);
    let hook = std::panic::take_hook();
    std::panic::set_hook(Box::new(|_| {}));
    let mut failures = Vec::new();
    for case in 0..cases {
        let mut rng = Rng(0x9e37_79b9_7f4a_7c15 ^ (case as u64 + 1).wrapping_mul(0x1000_0000_01b3));
        let (name, text) = &examples[rng.below(examples.len())];
        let mutated = mutate(text, &mut rng);
        if let Err(why) = run(&mutated, name) {
            let dir = root.join("target/fuzz-failures");
            let _ = std::fs::create_dir_all(&dir);
            let _ = std::fs::write(dir.join(format!("case-{case}.toml")), &mutated);
            failures.push(format!("case {case} (from {name}): {why}"));
        }
    }
    std::panic::set_hook(hook);
    assert!(failures.is_empty(), "{} of {cases} cases failed:\n{}", failures.len(), failures.join("\n"));
}

/// Found by the fuzzer (case 1085): a stroke of 1e-300 m is valid but its torques underflow to NaN; the
/// excitation is refused with a reason instead of printing null.
#[test]
fn an_extreme_stroke_is_refused_not_printed_as_nan() {
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../..");
    let path = root.join("examples/two-mass-engine-damped.toml");
    let text = std::fs::read_to_string(&path).unwrap().replace("stroke = \"50 mm\"", "stroke = 1e-300");
    let study = Study::from_toml(&text, &path.display().to_string()).expect("valid, if implausible");
    assert!(study.model().warnings.iter().any(|w| w.field == "stroke"), "a plausibility warning names the stroke");
    let err = study.excitation(2000.0).expect_err("not finite").to_string();
    assert!(err.contains("not finite"), "{err}");
}
