//! Measured order responses against the model's forced response.
//!
//! Measured file (CSV, header line): `speed_rpm,order,amplitude[,phase_deg]` and a `signal` column naming
//! the quantity and place of each row (`twist@pulley-flywheel`, `torque@coupling`, `angle@pulley`,
//! `speed@pulley`), as `holzer orders --output` writes them (its other columns are ignored), so a
//! measurement analysed by holzer feeds straight back; without a `signal` column every row is of the one
//! signal the caller names. Amplitudes in SI units (rad, N m, Pa, rad/s). Per signal and order: the
//! model's single-order amplitude at the measured speeds, the peak value and speed of each, and the RMS
//! difference over the measured speeds.

use serde::Serialize;

use super::{ForcedResponse, OrderKey};

/// One measured point of an order response.
#[derive(Clone, Debug, PartialEq)]
pub struct MeasuredPoint {
    /// `quantity@place`.
    pub signal: String,
    /// Speed of the reference node, rpm.
    pub speed_rpm: f64,
    /// Order, per revolution of the reference node.
    pub order: f64,
    /// Single amplitude, SI.
    pub amplitude: f64,
}

/// Reads a measured order-response CSV (see the module documentation); `signal` names the signal of a
/// file without a `signal` column.
///
/// # Errors
/// A message naming the line and column for a missing column, a value that is not a number, a negative
/// speed or amplitude, an order that is not positive, a file without a `signal` column when `signal` is
/// `None`, or no rows.
pub fn read_measured_orders(text: &str, signal: Option<&str>) -> Result<Vec<MeasuredPoint>, String> {
    let mut r = csv::ReaderBuilder::new().trim(csv::Trim::All).flexible(true).from_reader(text.as_bytes());
    let headers = r.headers().map_err(|e| e.to_string())?.clone();
    let col = |name: &str| headers.iter().position(|h| h == name);
    let (Some(cs), Some(co), Some(ca)) = (col("speed_rpm"), col("order"), col("amplitude")) else {
        let found: Vec<&str> = headers.iter().collect();
        return Err(format!("expected columns 'speed_rpm', 'order' and 'amplitude', found {}", found.join(", ")));
    };
    let csig = col("signal");
    if csig.is_none() && signal.is_none() {
        return Err("no 'signal' column: name the quantity and place (--quantity QUANTITY@PLACE)".into());
    }
    let mut out = Vec::new();
    for (k, rec) in r.records().enumerate() {
        let rec = rec.map_err(|e| e.to_string())?;
        let line = k + 2;
        let number = |c: usize, name: &str| crate::modal::compare::csv_number(&rec, c, name, line);
        let (speed, order, amplitude) = (number(cs, "speed_rpm")?, number(co, "order")?, number(ca, "amplitude")?);
        if speed < 0.0 || amplitude < 0.0 || order <= 0.0 {
            return Err(format!(
                "line {line}: speed {speed} rpm, order {order}, amplitude {amplitude}: the speed and amplitude \
                 must be >= 0 and the order > 0"
            ));
        }
        let name = match csig {
            Some(c) => rec.get(c).unwrap_or("").to_string(),
            None => signal.unwrap_or("").to_string(),
        };
        if !name.contains('@') {
            return Err(format!("line {line}, column 'signal': '{name}' is not QUANTITY@PLACE"));
        }
        out.push(MeasuredPoint { signal: name, speed_rpm: speed, order, amplitude });
    }
    if out.is_empty() {
        return Err("the file has no rows".into());
    }
    Ok(out)
}

/// One signal and order: measured against the model.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct OrderComparison {
    /// `quantity@place`.
    pub signal: String,
    /// Order, per revolution of the reference node.
    pub order: f64,
    /// Unit of the amplitudes.
    pub unit: String,
    /// The measured speeds, ascending, rpm.
    pub speeds_rpm: Vec<f64>,
    /// Measured amplitudes at them.
    pub measured: Vec<f64>,
    /// The model's amplitudes at them.
    pub model: Vec<f64>,
    /// Largest measured amplitude and its speed (rpm).
    pub measured_peak: f64,
    /// Speed of the measured peak, rpm.
    pub measured_peak_speed_rpm: f64,
    /// Largest model amplitude over the measured speeds.
    pub model_peak: f64,
    /// Speed of the model's peak, rpm.
    pub model_peak_speed_rpm: f64,
    /// (model peak - measured peak) / measured peak, %.
    pub peak_error_percent: f64,
    /// RMS of (model - measured) over the measured speeds.
    pub rms_difference: f64,
    /// RMS difference relative to the RMS of the measured amplitudes, %.
    pub rms_difference_percent: f64,
}

/// Converts a model series value to the measured signal's quantity: `speed` is the angle times the
/// vibration's angular frequency q w (w the reference speed in rad/s).
pub(crate) fn model_quantity(signal: &str) -> (&str, &str, bool) {
    let (q, at) = signal.split_once('@').unwrap_or((signal, ""));
    match q {
        "speed" => ("angle", at, true),
        other => (other, at, false),
    }
}

/// Compares `measured` with `response` (computed at the measured speeds and orders); points whose
/// signal or order the response lacks are reported in the returned notes instead.
pub fn compare_orders(response: &ForcedResponse, measured: &[MeasuredPoint]) -> (Vec<OrderComparison>, Vec<String>) {
    let mut keys: Vec<(String, f64)> = Vec::new();
    for p in measured {
        if !keys.iter().any(|(s, q)| *s == p.signal && *q == p.order) {
            keys.push((p.signal.clone(), p.order));
        }
    }
    let mut out = Vec::new();
    let mut notes = Vec::new();
    for (signal, order) in keys {
        let (quantity, at, speed) = model_quantity(&signal);
        let Some(series) = response.find(quantity, at, OrderKey::Order(order)) else {
            notes.push(format!("{signal}, order {order}: the model's forced response has no such series"));
            continue;
        };
        let mut points: Vec<&MeasuredPoint> =
            measured.iter().filter(|p| p.signal == signal && p.order == order).collect();
        points.sort_by(|a, b| a.speed_rpm.total_cmp(&b.speed_rpm));
        let model: Vec<f64> = points
            .iter()
            .map(|p| {
                let k = response.speeds_rpm.iter().position(|&n| n == p.speed_rpm).expect("computed at it");
                let w = p.speed_rpm * std::f64::consts::PI / 30.0;
                series.values[k] * if speed { order * w } else { 1.0 }
            })
            .collect();
        let meas: Vec<f64> = points.iter().map(|p| p.amplitude).collect();
        let speeds: Vec<f64> = points.iter().map(|p| p.speed_rpm).collect();
        let peak = |v: &[f64]| v.iter().enumerate().fold((0, f64::MIN), |b, (i, &x)| if x > b.1 { (i, x) } else { b });
        let (im, pm) = peak(&meas);
        let (ia, pa) = peak(&model);
        let n = meas.len() as f64;
        let rms = (meas.iter().zip(&model).map(|(a, b)| (a - b).powi(2)).sum::<f64>() / n).sqrt();
        let rms_meas = (meas.iter().map(|a| a * a).sum::<f64>() / n).sqrt();
        let unit = if speed { "rad/s".to_string() } else { series.unit.to_string() };
        out.push(OrderComparison {
            signal,
            order,
            unit,
            measured_peak: pm,
            measured_peak_speed_rpm: speeds[im],
            model_peak: pa,
            model_peak_speed_rpm: speeds[ia],
            peak_error_percent: if pm > 0.0 { 100.0 * (pa - pm) / pm } else { 0.0 },
            rms_difference: rms,
            rms_difference_percent: if rms_meas > 0.0 { 100.0 * rms / rms_meas } else { 0.0 },
            speeds_rpm: speeds,
            measured: meas,
            model,
        });
    }
    (out, notes)
}
