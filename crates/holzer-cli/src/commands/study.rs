//! `holzer study MODEL --vary PARAM=SPEC ... --samples N --method grid|lhs|monte-carlo --seed S`: a
//! design study of model variants built in memory; one row per variant (`--output study.csv|json`), a
//! summary per output (min / median / max, the most influential parameter by rank correlation).

use std::path::PathBuf;
use std::sync::atomic::{AtomicUsize, Ordering};

use clap::{Args, ValueEnum};
use holzer::model::parameter::Variation;
use holzer::variants::{design_study, rank_correlation, DesignOptions, DesignStudy, Sampling};
use serde::Serialize;

use crate::render::report::{columns, Report, Rows};
use crate::render::table::{sig, Table};
use crate::{load, render, Failure, Format, ModelArgs};

/// How variants are drawn.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum MethodArg {
    /// Every combination of --samples levels per range (a list's own values).
    Grid,
    /// Latin hypercube of --samples variants.
    Lhs,
    /// --samples independent random variants.
    MonteCarlo,
}

/// Options of `holzer study`.
#[derive(Args)]
pub struct StudyArgs {
    #[command(flatten)]
    pub model: ModelArgs,
    /// A varied field and its factors: PARAM=LOW:HIGH, PARAM=N(MEAN, SD) or PARAM=a,b,c, e.g.
    /// shaft.coupling.stiffness=0.85:1.15 (the names of holzer calibrate); repeat for more.
    #[arg(long, value_name = "PARAM=SPEC", required = true)]
    pub vary: Vec<String>,
    /// Variants (lhs, monte-carlo) or levels per range (grid).
    #[arg(long, value_name = "N", default_value_t = 10)]
    pub samples: usize,
    /// How variants are drawn.
    #[arg(long, value_enum, default_value_t = MethodArg::Lhs)]
    pub method: MethodArg,
    /// Seed of the random draws.
    #[arg(long, value_name = "S", default_value_t = 1)]
    pub seed: u64,
    /// A synthesised peak to report per variant, QUANTITY:PLACE (e.g. twist:pulley-flywheel,
    /// stress:crankshaft); repeatable. Runs the forced sweep.
    #[arg(long, value_name = "QUANTITY:PLACE")]
    pub peak: Vec<String>,
    /// Speeds of the forced sweep and range of the Campbell diagram, START:STOP:STEP in rpm (default:
    /// [analysis] speed_range).
    #[arg(long, value_name = "START:STOP:STEP")]
    pub speed: Option<String>,
    /// Write the rows here (.csv or .json).
    #[arg(long, value_name = "FILE")]
    pub output: Option<PathBuf>,
    /// Draw each peak and natural frequency over the variants (.svg or .png): a histogram, and a scatter
    /// against the parameter it follows most.
    #[arg(long, value_name = "FILE")]
    pub plot: Option<PathBuf>,
    /// Run only slice K of N (contiguous, variant numbers kept: the shards' CSVs concatenate).
    #[arg(long, value_name = "K/N")]
    pub shard: Option<String>,
}

/// Runs the command.
pub fn run(a: &StudyArgs) -> Result<(), Failure> {
    let study = load::study(&a.model)?;
    let output_kind = (a.output.as_deref())
        .map(|p| render::output::by_extension(p, "--output", &[("json", Format::Json), ("csv", Format::Csv)]))
        .transpose()?;
    let plot_kind = a.plot.as_deref().map(render::output::plot_kind).transpose()?;
    load::check_outputs(&a.model, &study, &[a.output.as_deref(), a.plot.as_deref()], Vec::new())?;
    let mut options = DesignOptions::default();
    options.variations = a
        .vary
        .iter()
        .map(|v| Variation::parse(v).map_err(|e| Failure::Input(format!("error: --vary {e}"))))
        .collect::<Result<_, _>>()?;
    options.samples = a.samples;
    options.seed = a.seed;
    options.sampling = match a.method {
        MethodArg::Grid => Sampling::Grid,
        MethodArg::Lhs => Sampling::LatinHypercube,
        MethodArg::MonteCarlo => Sampling::MonteCarlo,
    };
    options.peaks = a
        .peak
        .iter()
        .map(|p| {
            p.split_once(':')
                .map(|(q, at)| (q.to_string(), at.to_string()))
                .ok_or_else(|| Failure::Input(format!("error: --peak '{p}': expected QUANTITY:PLACE")))
        })
        .collect::<Result<_, _>>()?;
    if let Some(text) = &a.speed {
        let speeds = holzer::forced::parse_speeds(text).map_err(|e| Failure::Input(format!("error: --speed: {e}")))?;
        options.campbell.speed_rpm = Some((speeds[0], speeds[speeds.len() - 1].max(speeds[0] + 1.0)));
        options.forced.speeds_rpm = speeds;
    }
    options.shard = a.shard.as_deref().map(shard).transpose()?;
    let done = AtomicUsize::new(0);
    let bar = indicatif::ProgressBar::new(0);
    let progress = || {
        done.fetch_add(1, Ordering::Relaxed);
        bar.inc(1);
    };
    let result = {
        let n = holzer::variants::factors(&options.variations, options.samples, options.sampling, options.seed)
            .map(|f| f.len())
            .unwrap_or(0);
        bar.set_length(n as u64);
        design_study(&study, &options, &progress)
    };
    bar.finish_and_clear();
    let result = result?;
    let failed = result.rows.iter().filter(|r| r.error.is_some()).count();
    if failed > 0 {
        eprintln!("{failed} of {} variants failed (their rows say why)", result.rows.len());
    }
    let report = StudyReport { study: &result };
    render::report::emit(a.model.format, &report)?;
    if let (Some(path), Some(kind)) = (&a.output, output_kind) {
        render::report::write_file(path, &render::report::text(kind, &report)?)?;
    }
    if let (Some(path), Some(kind)) = (&a.plot, plot_kind) {
        render::study_plot::study(&result, path, kind)?;
    }
    Ok(())
}

/// `K/N` with 1 <= K <= N.
fn shard(text: &str) -> Result<(usize, usize), Failure> {
    let bad = || Failure::Input(format!("error: --shard '{text}': expected K/N with 1 <= K <= N, e.g. 2/4"));
    let (k, n) = text.split_once('/').ok_or_else(bad)?;
    let (k, n): (usize, usize) = (k.trim().parse().map_err(|_| bad())?, n.trim().parse().map_err(|_| bad())?);
    if k == 0 || k > n {
        return Err(bad());
    }
    Ok((k, n))
}

#[derive(Serialize)]
struct StudyReport<'a> {
    #[serde(flatten)]
    study: &'a DesignStudy,
}

impl StudyReport<'_> {
    /// Every output column: its name and its value per row (`None` for a failed row).
    fn outputs(&self) -> Vec<(String, Vec<Option<f64>>)> {
        let s = self.study;
        let modes = s.rows.iter().map(|r| r.modes_hz.len()).max().unwrap_or(0);
        let mut out = Vec::new();
        for k in 0..modes {
            out.push((format!("mode{k}_hz"), s.rows.iter().map(|r| r.modes_hz.get(k).copied()).collect()));
        }
        for (j, p) in s.peaks.iter().enumerate() {
            out.push((format!("peak:{p}"), s.rows.iter().map(|r| r.peaks.get(j).map(|x| x.0)).collect()));
            out.push((format!("peak_speed_rpm:{p}"), s.rows.iter().map(|r| r.peaks.get(j).map(|x| x.1)).collect()));
        }
        out
    }
}

impl Report for StudyReport<'_> {
    fn table(&self) -> String {
        let s = self.study;
        let ok: Vec<usize> = (0..s.rows.len()).filter(|&i| s.rows[i].error.is_none()).collect();
        let mut out = format!(
            "Design study: {} of {} variants, {} varied ({}), {} failed\n\n",
            s.rows.len(),
            s.total_variants,
            s.parameters.len(),
            s.parameters.join(", "),
            s.rows.len() - ok.len()
        );
        let mut t = Table::new(["output", "min", "median", "max", "most influential (rank correlation)"]);
        for (name, values) in self.outputs() {
            let v: Vec<f64> = ok.iter().filter_map(|&i| values[i]).collect();
            if v.is_empty() || v.iter().all(|&x| x == 0.0) {
                continue;
            }
            let mut sorted = v.clone();
            sorted.sort_by(f64::total_cmp);
            let influence = (0..s.parameters.len())
                .map(|j| {
                    let x: Vec<f64> =
                        ok.iter().filter(|&&i| values[i].is_some()).map(|&i| s.rows[i].values[j]).collect();
                    (j, rank_correlation(&x, &v))
                })
                .max_by(|a, b| a.1.abs().total_cmp(&b.1.abs()));
            t.row([
                name,
                sig(sorted[0], 5),
                sig(sorted[sorted.len() / 2], 5),
                sig(sorted[sorted.len() - 1], 5),
                influence.map_or("-".into(), |(j, r)| format!("{} ({r:+.2})", s.parameters[j])),
            ]);
        }
        out.push_str(&t.render());
        for r in s.rows.iter().filter(|r| r.error.is_some()).take(5) {
            out.push_str(&format!("variant {}: {}\n", r.variant, r.error.as_deref().unwrap_or("")));
        }
        out
    }

    fn csv_header(&self) -> Vec<String> {
        let mut h = columns(&["variant"]);
        h.extend(self.study.parameters.iter().cloned());
        h.extend(self.outputs().into_iter().map(|(n, _)| n));
        h.push("error".into());
        h
    }

    fn csv_rows(&self) -> Rows<'_> {
        let outputs = self.outputs();
        Box::new(self.study.rows.iter().enumerate().map(move |(i, r)| {
            let mut row = vec![r.variant.to_string()];
            row.extend(r.values.iter().map(|v| v.to_string()));
            row.extend(outputs.iter().map(|(_, v)| v[i].map_or(String::new(), |x| x.to_string())));
            row.push(r.error.clone().unwrap_or_default());
            row
        }))
    }
}
