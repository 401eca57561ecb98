//! Measured natural frequencies against the model's: each measured mode paired with a model mode, by the
//! modal assurance criterion where the measurement has shapes, else in frequency order; the frequency
//! error of each pair and the MAC matrix.
//!
//! Measured file (CSV, header line): `mode,frequency_hz[,damping_ratio]`, optionally `shape@<node>`
//! columns (the mode shape's amplitude at that node; any scale and sign), one row per measured mode.
//! MAC(m, a) = (phi_m . phi_a)^2 / ((phi_m . phi_m)(phi_a . phi_a)) over the measured nodes.

use serde::Serialize;

use super::Modes;

/// One measured mode.
#[derive(Clone, Debug, PartialEq)]
pub struct MeasuredMode {
    /// Its number in the file.
    pub mode: usize,
    /// Natural frequency, Hz.
    pub frequency_hz: f64,
    /// Modal damping ratio, if measured.
    pub damping_ratio: Option<f64>,
    /// Amplitudes at the nodes of [`MeasuredModes::nodes`] (empty without shapes).
    pub shape: Vec<f64>,
}

/// A measured set of modes.
#[derive(Clone, Debug, PartialEq)]
pub struct MeasuredModes {
    /// The nodes the shapes are given at (the `shape@<node>` columns, in order).
    pub nodes: Vec<String>,
    /// The modes, in file order.
    pub modes: Vec<MeasuredMode>,
}

/// Reads a measured-modes CSV (see the module documentation).
///
/// # Errors
/// A message naming the line and column for a missing column, a value that is not a number, a frequency
/// that is not positive, a damping ratio outside 0 .. 1, or no modes.
pub fn read_measured_modes(text: &str) -> Result<MeasuredModes, String> {
    let mut r = csv::ReaderBuilder::new().trim(csv::Trim::All).flexible(true).from_reader(text.as_bytes());
    let headers = r.headers().map_err(|e| e.to_string())?.clone();
    let col = |name: &str| headers.iter().position(|h| h == name);
    let (Some(cm), Some(cf)) = (col("mode"), col("frequency_hz")) else {
        let found: Vec<&str> = headers.iter().collect();
        return Err(format!("expected columns 'mode' and 'frequency_hz', found {}", found.join(", ")));
    };
    let cd = col("damping_ratio");
    let shapes: Vec<(usize, String)> =
        headers.iter().enumerate().filter_map(|(i, h)| h.strip_prefix("shape@").map(|n| (i, n.to_string()))).collect();
    let mut modes = Vec::new();
    for (k, rec) in r.records().enumerate() {
        let rec = rec.map_err(|e| e.to_string())?;
        let line = k + 2;
        let number = |c: usize, name: &str| csv_number(&rec, c, name, line);
        let mode = number(cm, "mode")?;
        if mode < 1.0 || mode.fract() != 0.0 {
            return Err(format!("line {line}, column 'mode': expected a whole number >= 1, got {mode}"));
        }
        let frequency_hz = number(cf, "frequency_hz")?;
        if frequency_hz <= 0.0 {
            return Err(format!("line {line}, column 'frequency_hz': must be positive, got {frequency_hz}"));
        }
        let damping_ratio = match cd {
            Some(c) if !rec.get(c).unwrap_or("").is_empty() => {
                let z = number(c, "damping_ratio")?;
                if !(0.0..1.0).contains(&z) {
                    return Err(format!("line {line}, column 'damping_ratio': expected 0 .. 1, got {z}"));
                }
                Some(z)
            }
            _ => None,
        };
        let shape =
            shapes.iter().map(|(c, n)| number(*c, &format!("shape@{n}"))).collect::<Result<Vec<f64>, String>>()?;
        modes.push(MeasuredMode { mode: mode as usize, frequency_hz, damping_ratio, shape });
    }
    if modes.is_empty() {
        return Err("no measured modes (one row per mode after the header)".into());
    }
    Ok(MeasuredModes { nodes: shapes.into_iter().map(|(_, n)| n).collect(), modes })
}

/// A measured mode and the model mode it is paired with.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ModePair {
    /// Measured natural frequency, Hz.
    pub measured: f64,
    /// The paired model mode's natural frequency, Hz.
    pub model: f64,
    /// (model - measured) / measured, %.
    pub error_percent: f64,
    /// MAC of the pair (with shapes).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub mac: Option<f64>,
    /// The measured mode's number in the file.
    pub measured_mode: usize,
    /// The model mode's number (as `holzer modes` numbers them).
    pub model_mode: usize,
}

/// The comparison of measured and model modes.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ModeComparison {
    /// One pair per measured mode, in file order.
    pub modes: Vec<ModePair>,
    /// MAC of every measured mode (rows) against every elastic model mode (columns), with shapes.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub mac: Option<Vec<Vec<f64>>>,
    /// How the modes were paired, and what was left out.
    pub notes: Vec<String>,
}

/// Pairs `measured` with the elastic modes of `model` (rigid-body modes left out): by MAC where shapes
/// are given (the pairs of highest MAC first, each model mode used once), else in frequency order.
///
/// # Errors
/// A message for a shape node the model does not have, or more measured modes than elastic model modes.
pub fn compare_modes(model: &Modes, measured: &MeasuredModes) -> Result<ModeComparison, String> {
    let elastic: Vec<&super::Mode> = model.modes.iter().filter(|m| !m.rigid_body).collect();
    if measured.modes.len() > elastic.len() {
        return Err(format!(
            "{} measured modes, but the model has {} elastic modes: ask for more (--modes)",
            measured.modes.len(),
            elastic.len()
        ));
    }
    let mut notes = Vec::new();
    let mut pairs: Vec<Option<usize>> = vec![None; measured.modes.len()];
    let mac = if measured.nodes.is_empty() {
        let mut order: Vec<usize> = (0..measured.modes.len()).collect();
        order.sort_by(|&a, &b| measured.modes[a].frequency_hz.total_cmp(&measured.modes[b].frequency_hz));
        for (rank, &i) in order.iter().enumerate() {
            pairs[i] = Some(rank);
        }
        notes.push("paired in frequency order (the measurement has no shapes)".into());
        None
    } else {
        let at: Vec<usize> = measured
            .nodes
            .iter()
            .map(|n| {
                model.nodes.iter().position(|m| m == n).ok_or_else(|| {
                    format!("column 'shape@{n}': the model has no node '{n}'; nodes: {}", model.nodes.join(", "))
                })
            })
            .collect::<Result<_, _>>()?;
        let matrix: Vec<Vec<f64>> = measured
            .modes
            .iter()
            .map(|m| {
                elastic
                    .iter()
                    .map(|a| mac_value(&m.shape, &at.iter().map(|&i| a.shape[i]).collect::<Vec<_>>()))
                    .collect()
            })
            .collect();
        let mut candidates: Vec<(usize, usize, f64)> =
            (0..matrix.len()).flat_map(|i| matrix[i].iter().enumerate().map(move |(j, &v)| (i, j, v))).collect();
        candidates.sort_by(|a, b| b.2.total_cmp(&a.2));
        let mut used = vec![false; elastic.len()];
        for (i, j, _) in candidates {
            if pairs[i].is_none() && !used[j] {
                pairs[i] = Some(j);
                used[j] = true;
            }
        }
        notes.push(format!("paired by MAC over {} measured nodes", at.len()));
        Some(matrix)
    };
    let modes = measured
        .modes
        .iter()
        .zip(&pairs)
        .map(|(m, &j)| {
            let j = j.expect("every measured mode is paired");
            let a = elastic[j];
            ModePair {
                measured: m.frequency_hz,
                model: a.frequency_hz,
                error_percent: 100.0 * (a.frequency_hz - m.frequency_hz) / m.frequency_hz,
                mac: mac.as_ref().map(|x| x[modes_row(measured, m)][j]),
                measured_mode: m.mode,
                model_mode: a.number,
            }
        })
        .collect();
    Ok(ModeComparison { modes, mac, notes })
}

fn modes_row(measured: &MeasuredModes, m: &MeasuredMode) -> usize {
    measured.modes.iter().position(|x| std::ptr::eq(x, m)).expect("a row of the file")
}

/// The finite number in column `c` (called `name`) of a CSV record on file line `line`, or the message
/// naming both.
pub(crate) fn csv_number(rec: &csv::StringRecord, c: usize, name: &str, line: usize) -> Result<f64, String> {
    let v = rec.get(c).unwrap_or("");
    v.parse::<f64>()
        .ok()
        .filter(|x| x.is_finite())
        .ok_or_else(|| format!("line {line}, column '{name}': '{v}' is not a number"))
}

/// MAC of two shapes over the same points; 0 when either is zero.
pub fn mac_value(a: &[f64], b: &[f64]) -> f64 {
    let dot = |x: &[f64], y: &[f64]| x.iter().zip(y).map(|(p, q)| p * q).sum::<f64>();
    let (ab, aa, bb) = (dot(a, b), dot(a, a), dot(b, b));
    if aa == 0.0 || bb == 0.0 {
        0.0
    } else {
        ab * ab / (aa * bb)
    }
}
