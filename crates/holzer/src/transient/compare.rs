//! How far one recorded trace is from another: the torque a meter on a coupling shaft reads against the
//! torque the engine produces (seed 000's question), a damped against an undamped run.

use serde::Serialize;

use super::Traces;
use crate::error::Error;

/// RMS difference of two traces of one run over a time window.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct TraceComparison {
    /// The reference trace, `quantity@place` (e.g. `applied@engine`).
    pub reference: String,
    /// The compared trace (e.g. `torque@coupling`).
    pub other: String,
    /// Unit of both.
    pub unit: String,
    /// Start of the window, s (the window ends with the run).
    pub from_s: f64,
    /// Means over the window, in the unit.
    pub mean_reference: f64,
    pub mean_other: f64,
    /// RMS of the reference about zero, in the unit.
    pub rms_reference: f64,
    /// sqrt(mean((other - reference)^2)), in the unit.
    pub rms_difference: f64,
    /// rms_difference / rms_reference (0 when the reference is identically zero and so is the difference).
    pub relative: f64,
    /// Largest |other - reference| in the window, in the unit.
    pub max_difference: f64,
}

/// Compares `other` with `reference` (both `quantity@place`, recorded in `traces`, same unit) over
/// `from` (s) to the end of the run. Means are time averages with the trapezoidal rule, so that an
/// adaptive step's uneven samples weigh by the time they span.
///
/// # Errors
/// [`Error::Input`] when a name is not `quantity@place`, is not recorded, the units differ, or the window
/// holds fewer than two samples.
pub fn compare(traces: &Traces, reference: &str, other: &str, from: f64) -> Result<TraceComparison, Error> {
    let find = |name: &str| {
        let (q, at) = name
            .split_once('@')
            .ok_or_else(|| Error::Input(format!("'{name}': expected quantity@place, e.g. torque@coupling")))?;
        traces.find(q.trim(), at.trim()).ok_or_else(|| {
            let known: Vec<String> = traces.series.iter().map(|s| format!("{}@{}", s.quantity, s.at)).collect();
            Error::Input(format!("'{name}' is not among the recorded traces: {}", known.join(", ")))
        })
    };
    let (a, b) = (find(reference)?, find(other)?);
    if a.unit != b.unit {
        return Err(Error::Input(format!(
            "cannot compare {reference} ({}) with {other} ({}): different units",
            a.unit, b.unit
        )));
    }
    let t = &traces.time;
    let first = t.partition_point(|&x| x < from);
    if t.len() < first + 2 {
        return Err(Error::Input(format!(
            "the comparison window from {from} s holds fewer than two samples (the run ends at {} s)",
            t.last().copied().unwrap_or(0.0)
        )));
    }
    let (mut span, mut ma, mut mb, mut sa, mut sd, mut maxd) = (0.0, 0.0, 0.0, 0.0, 0.0, 0.0_f64);
    for i in first..t.len() {
        maxd = maxd.max((b.values[i] - a.values[i]).abs());
        if i == first {
            continue;
        }
        let w = 0.5 * (t[i] - t[i - 1]);
        let (a0, a1, b0, b1) = (a.values[i - 1], a.values[i], b.values[i - 1], b.values[i]);
        span += 2.0 * w;
        ma += w * (a0 + a1);
        mb += w * (b0 + b1);
        sa += w * (a0 * a0 + a1 * a1);
        sd += w * ((b0 - a0).powi(2) + (b1 - a1).powi(2));
    }
    let rms_reference = (sa / span).sqrt();
    let rms_difference = (sd / span).sqrt();
    Ok(TraceComparison {
        reference: reference.to_string(),
        other: other.to_string(),
        unit: a.unit.to_string(),
        from_s: t[first],
        mean_reference: ma / span,
        mean_other: mb / span,
        rms_reference,
        rms_difference,
        relative: if rms_reference > 0.0 { rms_difference / rms_reference } else { 0.0 },
        max_difference: maxd,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::transient::Trace;

    #[test]
    fn rms_of_a_sine_difference() {
        // reference sin(t), other sin(t) + 0.5 cos(t) over whole periods: rms_ref = 1/sqrt 2, diff 0.5/sqrt 2.
        let n = 20_001;
        let time: Vec<f64> = (0..n).map(|i| i as f64 * 4.0 * std::f64::consts::PI / (n - 1) as f64).collect();
        let series = vec![
            Trace { quantity: "torque", at: "a".into(), unit: "N m", values: time.iter().map(|t| t.sin()).collect() },
            Trace {
                quantity: "torque",
                at: "b".into(),
                unit: "N m",
                values: time.iter().map(|t| t.sin() + 0.5 * t.cos()).collect(),
            },
        ];
        let tr = Traces {
            reference: "a".into(),
            time,
            series,
            steps: n - 1,
            rejected_steps: 0,
            max_iterations: 1,
            step_range: (0.0, 0.0),
            hysteresis_frequency: None,
            hysteresis_frequencies: vec![],
            notes: vec![],
            checks: vec![],
        };
        let c = compare(&tr, "torque@a", "torque@b", 0.0).unwrap();
        assert!((c.rms_reference - 0.5_f64.sqrt()).abs() < 1e-7);
        assert!((c.rms_difference - 0.5 * 0.5_f64.sqrt()).abs() < 1e-7);
        assert!((c.relative - 0.5).abs() < 1e-6);
        assert!((c.max_difference - 0.5).abs() < 1e-6);
        assert!(compare(&tr, "torque@a", "speed@b", 0.0).is_err());
        assert!(compare(&tr, "torque@a", "torque@b", 100.0).is_err());
    }
}
