//! `holzer orders TRACES.csv`: order analysis of recorded or measured traces: the order spectrum, order
//! tracking over a run-up and the speed-order map.

use std::f64::consts::PI;
use std::path::PathBuf;

use clap::{Args, ValueEnum};
use holzer::signal::{self, Interpolation, OrderAnalysis, OrderOptions, OrderTracking, Spectrum, SpeedOrderMap};
use serde::Serialize;

use super::measured::{self, locate_error, Columns};
use crate::render::output::Input;
use crate::render::report::{columns, JsonLayout, Rows};
use crate::render::table::{order_label, sig, Table};
use crate::units::RPM_TO_RAD_S;
use crate::{render, Failure, Format};

/// Unit of an angle column.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum AngleUnit {
    /// Radians.
    Rad,
    /// Degrees.
    Deg,
}

impl AngleUnit {
    /// A value in this unit times this factor is in rad.
    pub fn to_rad(self) -> f64 {
        match self {
            AngleUnit::Rad => 1.0,
            AngleUnit::Deg => PI / 180.0,
        }
    }
}

/// Unit of a speed column.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum SpeedUnit {
    /// rad/s.
    #[value(name = "rad/s")]
    RadPerS,
    /// Revolutions per minute.
    Rpm,
}

impl SpeedUnit {
    /// A value in this unit times this factor is in rad/s.
    pub fn to_rad_s(self) -> f64 {
        match self {
            SpeedUnit::RadPerS => 1.0,
            SpeedUnit::Rpm => RPM_TO_RAD_S,
        }
    }
}

/// Interpolation over the crank angle.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum InterpolationArg {
    /// Straight lines between samples.
    Linear,
    /// Local cubics through four samples.
    Cubic,
}

/// What `--plot` draws.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum PlotChoice {
    /// Speed-order colour map of the first signal.
    Map,
    /// The --orders of the first signal against speed.
    Tracking,
    /// The average order spectrum of the first signal.
    Spectrum,
}

/// Where the crank angle comes from.
#[derive(Args, Clone)]
pub struct AngleArgs {
    /// Column with the crank angle (unwrapped, increasing; see --unwrap), e.g. angle@pulley.
    #[arg(long, value_name = "COLUMN", conflicts_with_all = ["speed", "pulses"])]
    pub angle: Option<String>,
    /// Column with the angular speed, integrated to the angle (trapezoidal rule, 0 at the first row);
    /// `--speed` is the same option (its older name).
    #[arg(long = "speed-column", visible_alias = "speed", value_name = "COLUMN", conflicts_with = "pulses")]
    pub speed: Option<String>,
    /// CSV file of encoder pulse timestamps (s): the angle at the traces' times is interpolated from them
    /// (2 pi / teeth per pulse, 0 at the first pulse; rows outside the pulses are dropped).
    #[arg(long, value_name = "FILE", requires = "teeth")]
    pub pulses: Option<PathBuf>,
    /// Column of the pulse file holding the timestamps (default: its first column).
    #[arg(long, value_name = "COLUMN", requires = "pulses")]
    pub pulse_column: Option<String>,
    /// Encoder pulses (teeth) per revolution.
    #[arg(long, value_name = "N", requires = "pulses")]
    pub teeth: Option<usize>,
    /// Unit of the --angle column (and of --unwrap).
    #[arg(long, value_enum, value_name = "UNIT", default_value_t = AngleUnit::Rad)]
    pub angle_unit: AngleUnit,
    /// Unit of the --speed-column column.
    #[arg(long, value_enum, value_name = "UNIT", default_value_t = SpeedUnit::RadPerS)]
    pub speed_unit: SpeedUnit,
    /// The --angle column is wrapped with this period (in the angle unit, e.g. 720 for a crank angle in
    /// degrees over a four-stroke cycle): unwrap it.
    #[arg(long, value_name = "PERIOD", requires = "angle")]
    pub unwrap: Option<f64>,
    /// Name of the time column (s).
    #[arg(long, value_name = "COLUMN", default_value = "time_s")]
    pub time: String,
}

/// Options of `holzer orders`.
#[derive(Args)]
pub struct OrdersArgs {
    /// The traces: a CSV file with a header line, a time column (s) and named columns, e.g. the output of
    /// `holzer simulate --output traces.csv` (columns time_s, angle@pulley, speed@pulley, ...).
    pub traces: PathBuf,
    /// Column to analyse (repeatable; default: every column but the time and the angle source).
    #[arg(long, value_name = "COLUMN")]
    pub signal: Vec<String>,
    #[command(flatten)]
    pub angle: AngleArgs,
    /// Revolutions per cycle: 2 for a four-stroke engine (half orders), 1 for a two-stroke or per revolution.
    #[arg(long, value_name = "REV", default_value_t = 2.0)]
    pub cycle: f64,
    /// Orders to track against speed: start:stop:step or a comma list, e.g. 2,4,8 or 0.5:12:0.5.
    #[arg(long, value_name = "ORDERS")]
    pub orders: Option<String>,
    /// Whole cycles per FFT window.
    #[arg(long, value_name = "CYCLES", default_value_t = 1)]
    pub window: usize,
    /// Cycles from one window to the next (default 1: windows of several cycles slide by one).
    #[arg(long, value_name = "CYCLES", default_value_t = 1)]
    pub hop: usize,
    /// Equal angle steps per cycle (default: the smallest 2^a 3^b at least the most samples in a cycle).
    #[arg(long, value_name = "N")]
    pub samples: Option<usize>,
    /// Interpolation over the crank angle.
    #[arg(long, value_enum, default_value_t = InterpolationArg::Cubic)]
    pub interpolation: InterpolationArg,
    /// Keep orders up to this one (capped at the Nyquist order).
    #[arg(long, value_name = "ORDER", default_value_t = 24.0)]
    pub max_order: f64,
    /// Width of the speed bins of the speed-order map, rpm (default: a round number near a 40th of the speed
    /// range, wide enough to hold a window each).
    #[arg(long, value_name = "RPM")]
    pub speed_bin: Option<f64>,
    /// Output format on standard output.
    #[arg(long, value_enum, default_value_t = Format::Table)]
    pub format: Format,
    /// Also write the results to this file: .json (everything) or .csv (per window and order).
    #[arg(long, value_name = "FILE")]
    pub output: Option<PathBuf>,
    /// Draw the first signal's speed-order map, tracking or spectrum (.svg or .png).
    #[arg(long, value_name = "FILE")]
    pub plot: Option<PathBuf>,
    /// What --plot draws (default: the map when the record spans several speed bins, else the spectrum).
    #[arg(long, value_enum)]
    pub plot_kind: Option<PlotChoice>,
}

/// The crank angle at the samples of `columns`, and a description of where it came from.
pub struct CrankAngle {
    /// rad, one per sample.
    pub angle: Vec<f64>,
    /// e.g. "angle@pulley", "speed@pulley (integrated)", "encoder pulses.csv (60 teeth)".
    pub from: String,
}

/// The columns the angle source needs from the traces file.
pub fn angle_columns(a: &AngleArgs) -> Vec<String> {
    a.angle.iter().chain(&a.speed).cloned().collect()
}

/// Reads the traces' time, the angle source's columns and `wanted`; computes the crank angle at every row.
/// Rows outside an encoder's pulses are dropped.
pub fn read_with_angle(
    path: &std::path::Path,
    a: &AngleArgs,
    wanted: &[String],
) -> Result<(Columns, CrankAngle), Failure> {
    let source = angle_columns(a);
    if source.is_empty() && a.pulses.is_none() {
        let header = measured::header(path)?;
        let candidates: Vec<&String> =
            header.iter().filter(|h| h.starts_with("angle@") || h.starts_with("speed@")).collect();
        let hint = if candidates.is_empty() {
            String::new()
        } else {
            format!(" (columns there: {})", candidates.iter().map(|c| c.as_str()).collect::<Vec<_>>().join(", "))
        };
        return Err(Failure::Input(format!(
            "error: give the crank angle: --angle COLUMN, --speed-column COLUMN, or --pulses FILE --teeth N{hint}"
        )));
    }
    let mut names: Vec<&str> = source.iter().map(String::as_str).collect();
    names.extend(wanted.iter().map(String::as_str));
    let mut columns = measured::read(path, &a.time, &names)?;
    if let Some(col) = &a.angle {
        let scale = a.angle_unit.to_rad();
        let raw: Vec<f64> = columns.values[0].iter().map(|v| v * scale).collect();
        let angle = match a.unwrap {
            Some(p) => signal::unwrap_angle(&raw, p * scale).map_err(|e| locate_error(e, &columns))?,
            None => raw,
        };
        columns.values.remove(0);
        return Ok((columns, CrankAngle { angle, from: col.clone() }));
    }
    if let Some(col) = &a.speed {
        let scale = a.speed_unit.to_rad_s();
        let w: Vec<f64> = columns.values[0].iter().map(|v| v * scale).collect();
        let max = holzer::units::MAX_SPEED_RPM * crate::units::RPM_TO_RAD_S;
        if let Some(i) = w.iter().position(|v| v.abs() > max) {
            return Err(Failure::Input(format!(
                "error: {}:{}: column '{col}': speed {} rad/s is above the {} rpm that any rotating machine reaches \
                 (is --speed-unit right?)",
                columns.file,
                columns.line_of(i),
                w[i],
                holzer::units::MAX_SPEED_RPM
            )));
        }
        let angle = signal::integrate_speed(&columns.time, &w, 0.0).map_err(|e| locate_error(e, &columns))?;
        columns.values.remove(0);
        return Ok((columns, CrankAngle { angle, from: format!("{col} (integrated)") }));
    }
    // Encoder pulses.
    let (Some(file), Some(teeth)) = (&a.pulses, a.teeth) else {
        return Err(Failure::Input("error: --pulses needs --teeth".into()));
    };
    let pulse_col = match &a.pulse_column {
        Some(c) => c.clone(),
        None => measured::header(file)?.first().cloned().unwrap_or_default(),
    };
    let pulses = measured::read(file, &pulse_col, &[])?;
    let enc = signal::encoder_speed(&pulses.time, teeth).map_err(|e| locate_error(e, &pulses))?;
    let (p0, p1) = (enc.pulse_time[0], enc.pulse_time[enc.pulse_time.len() - 1]);
    let keep: Vec<usize> =
        (0..columns.time.len()).filter(|&i| columns.time[i] >= p0 && columns.time[i] <= p1).collect();
    if keep.len() < 2 {
        return Err(Failure::Input(format!(
            "error: {}: fewer than two rows lie between the first and the last pulse of {} ({p0} .. {p1} s)",
            columns.file,
            file.display()
        )));
    }
    columns.time = keep.iter().map(|&i| columns.time[i]).collect();
    columns.lines = keep.iter().map(|&i| columns.lines[i]).collect();
    for v in &mut columns.values {
        *v = keep.iter().map(|&i| v[i]).collect();
    }
    let angle = signal::interpolate(&enc.pulse_time, &enc.pulse_angle, &columns.time, Interpolation::Cubic)
        .map_err(|e| locate_error(e, &columns))?;
    Ok((columns, CrankAngle { angle, from: format!("encoder {} ({teeth} teeth)", file.display()) }))
}

/// The whole result, as JSON.
#[derive(Serialize)]
struct Report {
    file: String,
    angle_from: String,
    cycle_revolutions: f64,
    samples_per_cycle: usize,
    window_cycles: usize,
    hop_cycles: usize,
    interpolation: Interpolation,
    cycles: usize,
    windows: usize,
    speed_rpm_min: f64,
    speed_rpm_max: f64,
    signals: Vec<SignalReport>,
    /// The --orders: tracked, and the orders of the CSV rows.
    #[serde(skip)]
    track: Vec<f64>,
}

#[derive(Serialize)]
struct SignalReport {
    column: String,
    /// Coherent average over the windows.
    average: Spectrum,
    /// The --orders against the windows' speed (no tracks without --orders).
    tracking: OrderTracking,
    /// Every kept order in speed bins.
    map: SpeedOrderMap,
    #[serde(skip)]
    analysis: OrderAnalysis,
}

/// A round bin width (1, 2 or 5 times a power of ten): at least a 40th of the speed range and 1.5 times the
/// typical speed step between windows, so that a run-up leaves no empty bins; 10 rpm for a steady record.
fn default_bin(a: &OrderAnalysis) -> f64 {
    let (lo, hi) = speed_range(a);
    let mut speeds: Vec<f64> = a.windows.iter().map(|w| w.speed_rpm).collect();
    speeds.sort_by(f64::total_cmp);
    let mut steps: Vec<f64> = speeds.windows(2).map(|w| w[1] - w[0]).collect();
    steps.sort_by(f64::total_cmp);
    let step = steps.get(steps.len() / 2).copied().unwrap_or(0.0);
    let raw = ((hi - lo) / 40.0).max(1.5 * step);
    if raw.is_nan() || raw <= 0.01 {
        return 10.0;
    }
    let p = 10f64.powf(raw.log10().floor());
    [1.0, 2.0, 5.0, 10.0].into_iter().map(|m| m * p).find(|&b| b >= raw).unwrap_or(10.0 * p)
}

/// The columns to analyse: the --signal ones, else every column but the time and the angle source.
fn signal_columns(a: &OrdersArgs, source: &[String]) -> Result<Vec<String>, Failure> {
    if a.signal.is_empty() {
        let header = measured::header(&a.traces)?;
        let chosen: Vec<String> =
            header.into_iter().filter(|h| *h != a.angle.time && !source.contains(h) && !h.is_empty()).collect();
        if chosen.is_empty() {
            return Err(Failure::Input(format!(
                "error: {}: no column to analyse besides the time and the angle source; give --signal COLUMN",
                a.traces.display()
            )));
        }
        Ok(chosen)
    } else {
        Ok(a.signal.clone())
    }
}

/// Runs the command.
pub fn run(a: &OrdersArgs) -> Result<(), Failure> {
    let plot_kind = a.plot.as_deref().map(render::output::plot_kind).transpose()?;
    let output_kind = (a.output.as_deref())
        .map(|p| render::output::by_extension(p, "--output", &[("json", Format::Json), ("csv", Format::Csv)]))
        .transpose()?;
    let mut inputs = vec![Input { what: "traces CSV", path: a.traces.clone() }];
    inputs.extend(a.angle.pulses.iter().map(|p| Input { what: "pulse file", path: p.clone() }));
    render::output::check_outputs(&[a.output.as_deref(), a.plot.as_deref()], &inputs)?;
    let track_orders = a
        .orders
        .as_deref()
        .map(holzer::campbell::parse_orders)
        .transpose()
        .map_err(|e| Failure::Input(format!("error: --orders: {e}")))?
        .unwrap_or_default();
    if let Some(b) = a.speed_bin {
        if !(b.is_finite() && b > 0.0) {
            return Err(Failure::Input(format!("error: --speed-bin must be a positive number of rpm, got {b}")));
        }
    }
    let source = angle_columns(&a.angle);
    let signals = signal_columns(a, &source)?;
    let (columns, crank) = read_with_angle(&a.traces, &a.angle, &signals)?;
    let options = OrderOptions {
        cycle_revolutions: a.cycle,
        samples_per_cycle: a.samples,
        interpolation: match a.interpolation {
            InterpolationArg::Linear => Interpolation::Linear,
            InterpolationArg::Cubic => Interpolation::Cubic,
        },
        window_cycles: a.window,
        hop_cycles: a.hop,
        max_order: Some(a.max_order),
    };
    let mut reports = Vec::new();
    for (name, values) in signals.iter().zip(&columns.values) {
        let analysis = signal::order_analysis(&columns.time, &crank.angle, values, &options).map_err(|e| match e {
            holzer::Error::Input(m) => {
                locate_error(holzer::Error::Input(m.replacen("signal:", &format!("column '{name}':"), 1)), &columns)
            }
            other => locate_error(other, &columns),
        })?;
        let tracking = analysis.tracking(&track_orders).map_err(|e| Failure::Input(format!("error: --orders: {e}")))?;
        let bin = a.speed_bin.unwrap_or_else(|| default_bin(&analysis));
        let map = analysis.speed_order_map(bin).map_err(|e| Failure::Input(format!("error: --speed-bin: {e}")))?;
        reports.push(SignalReport { column: name.clone(), average: analysis.average.clone(), tracking, map, analysis });
    }
    let first = &reports[0].analysis;
    let (lo, hi) = speed_range(first);
    let report = Report {
        file: columns.file.clone(),
        angle_from: crank.from.clone(),
        cycle_revolutions: a.cycle,
        samples_per_cycle: first.samples_per_cycle,
        window_cycles: a.window,
        hop_cycles: a.hop,
        interpolation: first.interpolation,
        cycles: first.cycles,
        windows: first.windows.len(),
        speed_rpm_min: lo,
        speed_rpm_max: hi,
        signals: reports,
        track: track_orders,
    };
    render::report::emit(a.format, &report)?;
    if let (Some(path), Some(kind)) = (&a.output, output_kind) {
        // The file holds what --format would print.
        render::report::write_file(path, &render::report::text(kind, &report)?)?;
    }
    if let (Some(path), Some(kind)) = (&a.plot, plot_kind) {
        let s = &report.signals[0];
        let filled = s.map.windows.iter().filter(|&&c| c > 0).count();
        let choice = a.plot_kind.unwrap_or(if filled >= 3 { PlotChoice::Map } else { PlotChoice::Spectrum });
        match choice {
            PlotChoice::Map => render::orders_plot::speed_order_map(&s.map, &s.column, path, kind)?,
            PlotChoice::Spectrum => render::orders_plot::spectrum(&s.average, &s.column, path, kind)?,
            PlotChoice::Tracking => {
                if report.track.is_empty() {
                    return Err(Failure::Input("error: --plot-kind tracking needs --orders".into()));
                }
                render::orders_plot::tracking(&s.tracking, &s.column, path, kind)?
            }
        }
    }
    Ok(())
}

fn speed_range(a: &OrderAnalysis) -> (f64, f64) {
    a.windows.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), w| (lo.min(w.speed_rpm), hi.max(w.speed_rpm)))
}

fn table(r: &Report, track: &[f64]) -> String {
    let mut out = format!(
        "Order analysis of {}\ncrank angle from {}; cycle {} rev; {} samples per cycle ({} interpolation); {} complete cycles, \
         {} windows of {} cycle(s); {} .. {} rpm\n",
        r.file,
        r.angle_from,
        r.cycle_revolutions,
        r.samples_per_cycle,
        match r.interpolation {
            Interpolation::Linear => "linear",
            Interpolation::Cubic => "cubic",
        },
        r.cycles,
        r.windows,
        r.window_cycles,
        sig(r.speed_rpm_min, 5),
        sig(r.speed_rpm_max, 5)
    );
    for s in &r.signals {
        let a = &s.analysis;
        let means: Vec<f64> = a.windows.iter().map(|w| w.mean).collect();
        let p2p = a.windows.iter().map(|w| w.peak_to_peak).fold(0.0, f64::max);
        out.push_str(&format!(
            "\n{}: mean {} (windows {} .. {}), largest peak-to-peak of a window {}\n",
            s.column,
            sig(s.average.mean, 6),
            sig(means.iter().copied().fold(f64::INFINITY, f64::min), 6),
            sig(means.iter().copied().fold(f64::NEG_INFINITY, f64::max), 6),
            sig(p2p, 5)
        ));
        // The largest orders: by their largest amplitude over the windows.
        let mut rows: Vec<(usize, f64, usize)> = (0..a.orders.len())
            .map(|k| {
                let (best, at) = a.windows.iter().enumerate().fold((0.0, 0), |(b, i), (j, w)| {
                    if w.amplitude[k] > b {
                        (w.amplitude[k], j)
                    } else {
                        (b, i)
                    }
                });
                (k, best, at)
            })
            .collect();
        rows.sort_by(|x, y| y.1.total_cmp(&x.1));
        rows.truncate(12);
        rows.sort_by_key(|x| x.0);
        let mut tab =
            Table::new(["order", "average amplitude", "average phase [deg]", "largest amplitude", "at [rpm]"]);
        for (k, best, at) in rows {
            tab.row([
                order_label(a.orders[k]),
                sig(s.average.amplitude[k], 5),
                format!("{:.1}", s.average.phase_deg[k]),
                sig(best, 5),
                format!("{:.1}", a.windows[at].speed_rpm),
            ]);
        }
        out.push_str(&tab.render());
        if !track.is_empty() {
            let mut head = vec!["time [s]".to_string(), "speed [rpm]".into(), "mean".into(), "peak-to-peak".into()];
            head.extend(track.iter().map(|q| format!("order {}", order_label(*q))));
            let mut tab = Table::new(head);
            let t = &s.tracking;
            for i in 0..t.time.len() {
                let mut row = vec![
                    sig(t.time[i], 5),
                    format!("{:.1}", t.speed_rpm[i]),
                    sig(t.mean[i], 5),
                    sig(t.peak_to_peak[i], 5),
                ];
                row.extend(t.tracks.iter().map(|k| sig(k.amplitude[i], 5)));
                tab.row(row);
            }
            out.push_str(&format!("\nOrder tracking of {} (amplitude per window):\n", s.column));
            out.push_str(&tab.render());
        }
    }
    out
}

impl render::report::Report for Report {
    const JSON: JsonLayout = JsonLayout::Compact;

    fn table(&self) -> String {
        table(self, &self.track)
    }

    fn csv_header(&self) -> Vec<String> {
        columns(&[
            "signal",
            "window",
            "first_cycle",
            "start_time_s",
            "end_time_s",
            "speed_rad_s",
            "speed_rpm",
            "mean",
            "peak_to_peak",
            "order",
            "amplitude",
            "phase_deg",
        ])
    }

    /// One row per signal, window and order (the --orders, else every kept order).
    fn csv_rows(&self) -> Rows<'_> {
        Box::new(self.signals.iter().flat_map(move |s| {
            let a = &s.analysis;
            let idx: Vec<usize> = if self.track.is_empty() {
                (0..a.orders.len()).collect()
            } else {
                self.track.iter().filter_map(|&q| a.order_index(q).ok()).collect()
            };
            a.windows.iter().enumerate().flat_map(move |(i, w)| {
                idx.clone().into_iter().map(move |k| {
                    let mut row = vec![s.column.clone(), i.to_string(), w.first_cycle.to_string()];
                    let (q, amplitude, phase) = (a.orders[k], w.amplitude[k], w.phase_deg[k]);
                    let numbers =
                        [w.start_time, w.end_time, w.speed, w.speed_rpm, w.mean, w.peak_to_peak, q, amplitude, phase];
                    row.extend(numbers.map(|x| x.to_string()));
                    row
                })
            })
        }))
    }
}
