//! Design studies: many variants of one model, each analysed in memory (never written as files).
//!
//! Each `--vary NAME=SPEC` ([`Variation`]) spreads a model field by factors of its value; the variants are
//! drawn by [`Sampling`] (a full grid, a Latin hypercube or plain Monte Carlo, seeded ChaCha8 so a seed gives
//! the same variants on every machine), and each runs the modal analysis, the Campbell diagram's critical
//! speeds in the speed range and, when peaks are asked for, the forced sweep's synthesised peaks. Variants
//! run in parallel (rayon), each on its own, so the rows are the same for any number of threads. A variant
//! whose values are invalid (a normal spread that makes a stiffness negative) reports its error in its row
//! and the study goes on.
//!
//! Cost: one assembly, modal analysis, Campbell and (with peaks) forced sweep per variant.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;
use serde::Serialize;

use crate::campbell::{CampbellOptions, CriticalSpeed};
use crate::error::Error;
use crate::forced::{ForcedOptions, OrderKey};
use crate::modal::ModalOptions;
use crate::model::parameter::{Spread, Variation};
use crate::study::Study;

/// How the variants are drawn.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Sampling {
    /// Every combination of `samples` evenly spaced levels per range (a list's own values).
    Grid,
    /// `samples` variants, each parameter's range cut into `samples` strata, one variant per stratum
    /// (Latin hypercube: McKay, Beckman and Conover 1979).
    LatinHypercube,
    /// `samples` independent random variants.
    MonteCarlo,
}

/// What a design study runs.
#[derive(Clone, Debug, PartialEq)]
#[non_exhaustive]
pub struct DesignOptions {
    /// The varied fields and their spreads.
    pub variations: Vec<Variation>,
    /// Variants (Latin hypercube, Monte Carlo) or levels per range (grid).
    pub samples: usize,
    /// How they are drawn.
    pub sampling: Sampling,
    /// Seed of the random draws.
    pub seed: u64,
    /// `(quantity, place)` whose synthesised peak over the speeds each variant reports.
    pub peaks: Vec<(String, String)>,
    /// The forced sweep's speeds (and orders), when peaks are asked for.
    pub forced: ForcedOptions,
    /// The Campbell diagram's speed range (rpm; default the model's).
    pub campbell: CampbellOptions,
    /// `(k, n)`: only the k-th of n contiguous slices of the variants (k from 1).
    pub shard: Option<(usize, usize)>,
}

impl Default for DesignOptions {
    fn default() -> Self {
        DesignOptions {
            variations: Vec::new(),
            samples: 10,
            sampling: Sampling::LatinHypercube,
            seed: 1,
            peaks: Vec::new(),
            forced: ForcedOptions::default(),
            campbell: CampbellOptions::default(),
            shard: None,
        }
    }
}

/// One variant's results.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct VariantRow {
    /// Its number in the whole study, from 0.
    pub variant: usize,
    /// The varied values used, SI (the model's value times the factor), in the order of the variations.
    pub values: Vec<f64>,
    /// Natural frequencies by mode index (as `holzer modes`: rigid-body modes first, at 0 Hz), Hz.
    pub modes_hz: Vec<f64>,
    /// Critical speeds in the Campbell diagram's speed range.
    pub critical_speeds: Vec<CriticalSpeed>,
    /// Per `peaks` entry: the synthesised peak (SI) and its speed (rpm).
    pub peaks: Vec<(f64, f64)>,
    /// Why the variant failed; its other fields are then empty.
    pub error: Option<String>,
}

/// The result of [`design_study`].
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct DesignStudy {
    /// The varied fields, as given.
    pub parameters: Vec<String>,
    /// Their SI units.
    pub units: Vec<&'static str>,
    /// The peaks, as `<quantity>:<place>`.
    pub peaks: Vec<String>,
    /// How many variants the whole study has (all shards).
    pub total_variants: usize,
    /// This shard's rows, in variant order.
    pub rows: Vec<VariantRow>,
}

/// The variants' factors (rows of one factor per variation) of the whole study.
///
/// # Errors
/// [`Error::Input`] for 0 samples, a grid over a normal spread, or a grid of more than 10^7 variants.
pub fn factors(
    variations: &[Variation],
    samples: usize,
    sampling: Sampling,
    seed: u64,
) -> Result<Vec<Vec<f64>>, Error> {
    if samples == 0 {
        return Err(Error::Input("--samples 0: a study needs at least one variant".into()));
    }
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    match sampling {
        Sampling::Grid => {
            let mut levels = Vec::new();
            for v in variations {
                levels.push(match &v.spread {
                    Spread::Range { low, high } if samples == 1 => vec![(low + high) / 2.0],
                    Spread::Range { low, high } => {
                        (0..samples).map(|i| low + (high - low) * i as f64 / (samples - 1) as f64).collect()
                    }
                    Spread::List(l) => l.clone(),
                    Spread::Normal { .. } => {
                        return Err(Error::Input(format!(
                            "{}: a grid needs ranges or lists, not a normal spread (use --method lhs or monte-carlo)",
                            v.parameter
                        )))
                    }
                });
            }
            let total: f64 = levels.iter().map(|l| l.len() as f64).product();
            if total > 1e7 {
                return Err(Error::Input(format!("the grid has {total:.0} variants (limit 10^7): fewer --samples")));
            }
            let mut rows = vec![Vec::new()];
            for l in &levels {
                rows = rows.into_iter().flat_map(|r| l.iter().map(move |&x| [r.clone(), vec![x]].concat())).collect();
            }
            Ok(rows)
        }
        Sampling::LatinHypercube | Sampling::MonteCarlo => {
            let mut columns = Vec::new();
            for v in variations {
                let u: Vec<f64> = match sampling {
                    Sampling::LatinHypercube => {
                        let mut strata: Vec<usize> = (0..samples).collect();
                        // Fisher-Yates with the seeded generator.
                        for i in (1..samples).rev() {
                            strata.swap(i, rng.random_range(0..=i));
                        }
                        strata.iter().map(|&s| (s as f64 + rng.random::<f64>()) / samples as f64).collect()
                    }
                    _ => (0..samples).map(|_| rng.random::<f64>()).collect(),
                };
                columns.push(u.into_iter().map(|u| quantile(&v.spread, u)).collect::<Vec<f64>>());
            }
            Ok((0..samples).map(|i| columns.iter().map(|c| c[i]).collect()).collect())
        }
    }
}

/// The factor at probability `u` in (0, 1).
fn quantile(spread: &Spread, u: f64) -> f64 {
    let u = u.clamp(1e-12, 1.0 - 1e-12);
    match spread {
        Spread::Range { low, high } => low + u * (high - low),
        Spread::Normal { mean, sd } => mean + sd * probit(u),
        Spread::List(l) => l[((u * l.len() as f64) as usize).min(l.len() - 1)],
    }
}

/// The standard normal quantile: Acklam's rational approximation (relative error below 1.2e-9), enough
/// for drawing samples.
fn probit(p: f64) -> f64 {
    const A: [f64; 6] = [
        -3.969683028665376e1,
        2.209460984245205e2,
        -2.759285104469687e2,
        1.383577518672690e2,
        -3.066479806614716e1,
        2.506628277459239,
    ];
    const B: [f64; 5] =
        [-5.447609879822406e1, 1.615858368580409e2, -1.556989798598866e2, 6.680131188771972e1, -1.328068155288572e1];
    const C: [f64; 6] = [
        -7.784894002430293e-3,
        -3.223964580411365e-1,
        -2.400758277161838,
        -2.549732539343734,
        4.374664141464968,
        2.938163982698783,
    ];
    const D: [f64; 4] = [7.784695709041462e-3, 3.224671290700398e-1, 2.445134137142996, 3.754408661907416];
    let tail = |q: f64| {
        (((((C[0] * q + C[1]) * q + C[2]) * q + C[3]) * q + C[4]) * q + C[5])
            / ((((D[0] * q + D[1]) * q + D[2]) * q + D[3]) * q + 1.0)
    };
    if p < 0.02425 {
        tail((-2.0 * p.ln()).sqrt())
    } else if p > 1.0 - 0.02425 {
        -tail((-2.0 * (1.0 - p).ln()).sqrt())
    } else {
        let q = p - 0.5;
        let r = q * q;
        (((((A[0] * r + A[1]) * r + A[2]) * r + A[3]) * r + A[4]) * r + A[5]) * q
            / (((((B[0] * r + B[1]) * r + B[2]) * r + B[3]) * r + B[4]) * r + 1.0)
    }
}

/// Runs the design study of `base` (see the module documentation); `progress` is called once per
/// finished variant (from any thread).
///
/// # Errors
/// [`Error::Input`] for an unknown field, a field that is 0 in the model, bad samples or shard; a
/// variant's own failure is its row's `error`.
pub fn design_study(base: &Study, options: &DesignOptions, progress: &(dyn Fn() + Sync)) -> Result<DesignStudy, Error> {
    let model = base.model();
    let initial: Vec<f64> = options
        .variations
        .iter()
        .map(|v| model.parameter(&v.parameter).map_err(Error::Input))
        .collect::<Result<_, _>>()?;
    for (v, &x) in options.variations.iter().zip(&initial) {
        if x == 0.0 {
            return Err(Error::Input(format!("{} is 0 in the model: a factor cannot vary it", v.parameter)));
        }
    }
    let all = factors(&options.variations, options.samples, options.sampling, options.seed)?;
    let total = all.len();
    let range = match options.shard {
        None => 0..total,
        Some((k, n)) if n >= 1 && (1..=n).contains(&k) => (k - 1) * total / n..k * total / n,
        Some((k, n)) => return Err(Error::Input(format!("--shard {k}/{n}: expected K/N with 1 <= K <= N"))),
    };
    let reference = base.system().nodes[base.system().reference].name.clone();
    let rows: Vec<VariantRow> = range
        .into_par_iter()
        .map(|i| {
            let values: Vec<f64> = initial.iter().zip(&all[i]).map(|(x, f)| x * f).collect();
            let row = variant(base, &reference, options, &values).unwrap_or_else(|e| VariantRow {
                variant: i,
                values: values.clone(),
                modes_hz: Vec::new(),
                critical_speeds: Vec::new(),
                peaks: Vec::new(),
                error: Some(e.to_string()),
            });
            progress();
            VariantRow { variant: i, ..row }
        })
        .collect();
    Ok(DesignStudy {
        parameters: options.variations.iter().map(|v| v.parameter.to_string()).collect(),
        units: options.variations.iter().map(|v| v.parameter.unit()).collect(),
        peaks: options.peaks.iter().map(|(q, p)| format!("{q}:{p}")).collect(),
        total_variants: total,
        rows,
    })
}

/// One variant's analyses.
fn variant(base: &Study, reference: &str, options: &DesignOptions, values: &[f64]) -> Result<VariantRow, Error> {
    let mut model = base.model().clone();
    for (v, &x) in options.variations.iter().zip(values) {
        model.set_parameter(&v.parameter, x).map_err(Error::Input)?;
    }
    model.check()?;
    let study = Study::new(model, Some(reference))?;
    let modal = ModalOptions::default().skip_damped(true).torsional_only(true);
    let modes = study.modes(&modal)?;
    let campbell = study.campbell(&options.campbell.clone().modal(modal))?;
    let mut peaks = Vec::new();
    if !options.peaks.is_empty() {
        let mut forced = options.forced.clone();
        forced.only = Some(options.peaks.clone());
        // A pair's twist (`twist:a-b`) is an output only when the pair is asked for.
        for (q, at) in &options.peaks {
            if let (true, Some((a, b))) = (q == "twist", at.split_once('-')) {
                if study.system().node_index(a).is_some() && study.system().node_index(b).is_some() {
                    forced.twists.push((a.to_string(), b.to_string()));
                }
            }
        }
        let r = study.forced(&forced)?;
        for (q, at) in &options.peaks {
            let s = r.find(q, at, OrderKey::Synthesis).ok_or_else(|| {
                Error::Input(format!("--peak {q}:{at}: the forced response has no synthesised {q} at '{at}'"))
            })?;
            let (k, v) = s.values.iter().enumerate().fold((0, f64::MIN), |b, (k, &v)| if v > b.1 { (k, v) } else { b });
            peaks.push((v, r.speeds_rpm[k]));
        }
    }
    Ok(VariantRow {
        variant: 0,
        values: values.to_vec(),
        modes_hz: modes.modes.iter().map(|m| m.frequency_hz).collect(),
        critical_speeds: campbell.critical_speeds,
        peaks,
        error: None,
    })
}

/// Spearman's rank correlation of two equally long samples (ties get their mean rank); 0 when either is
/// constant.
pub fn rank_correlation(a: &[f64], b: &[f64]) -> f64 {
    let rank = |v: &[f64]| -> Vec<f64> {
        let mut idx: Vec<usize> = (0..v.len()).collect();
        idx.sort_by(|&i, &j| v[i].total_cmp(&v[j]));
        let mut r = vec![0.0; v.len()];
        let mut k = 0;
        while k < idx.len() {
            let mut e = k;
            while e + 1 < idx.len() && v[idx[e + 1]] == v[idx[k]] {
                e += 1;
            }
            for &i in &idx[k..=e] {
                r[i] = (k + e) as f64 / 2.0;
            }
            k = e + 1;
        }
        r
    };
    let (ra, rb) = (rank(a), rank(b));
    let n = a.len() as f64;
    let (ma, mb) = (ra.iter().sum::<f64>() / n, rb.iter().sum::<f64>() / n);
    let cov: f64 = ra.iter().zip(&rb).map(|(x, y)| (x - ma) * (y - mb)).sum();
    let va: f64 = ra.iter().map(|x| (x - ma).powi(2)).sum();
    let vb: f64 = rb.iter().map(|y| (y - mb).powi(2)).sum();
    if va == 0.0 || vb == 0.0 {
        0.0
    } else {
        cov / (va * vb).sqrt()
    }
}
