//! Checks of the forced response against what the elements may carry: a flexible coupling's vibratory
//! torque and power loss (DIN 740-2), its speed, and a damper's dissipated power and ring temperature.
//!
//! Each check is evaluated at every speed and reported at its worst speed (largest utilisation), with the
//! utilisation at every speed beside it. Definitions (docs/checks.md):
//! - `vibratory_torque`: the synthesised torque half-range through the coupling (elastic and damping
//!   parts: what its rubber carries) against T_KW / (S_t S_f(f)), f the frequency of the order with the
//!   largest torque amplitude at that speed, S_f = max(1, sqrt(f / 10 Hz));
//! - `power_loss`: sum over the orders of the mean power of its damping, pi eta C theta_k^2 f_k (= psi
//!   T_W,k^2 f_k / (2 C) with the elastic torque T_W,k = C theta_k), against P_KV;
//!   (at the ambient temperature in service, see [`crate::model::flexible::Rating::power_loss_limit`]);
//! - `nominal_torque`: the mean torque the coupling carries at that speed (`mean_torques`) against
//!   T_KN / S_t;
//! - `max_speed`: the coupling's speed against n_Kmax;
//! - `damper_power`: a damper's mean dissipated power (all orders) against its `power_allowed`;
//! - `ring_temperature`: the steady ring temperature T_amb + P / (h A) against `max_temperature`; its
//!   utilisation is the temperature rise over the allowed rise.

use serde::Serialize;

use super::{ForcedResponse, OrderKey};
use crate::system::{ElementKind, System};

/// One criterion of one element over the speed range, at its worst speed.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Check {
    /// The element's name.
    pub element: String,
    /// Its kind as the model file names it: `coupling` or `damper`.
    pub kind: &'static str,
    /// `vibratory_torque`, `power_loss`, `nominal_torque`, `max_speed`, `damper_power` or
    /// `ring_temperature` (forced); `max_torque`, `max_torque_rare` or `torque_range` (time domain).
    pub criterion: &'static str,
    /// The value at the worst speed, in `unit`.
    pub value: f64,
    /// The permissible value there, in `unit` (a frequency-dependent limit is the one at that speed).
    pub limit: f64,
    /// `N m`, `W`, `rpm` or `degC`.
    pub unit: &'static str,
    /// The worst speed of the reference node, rpm.
    pub speed_rpm: f64,
    /// value / limit at the worst speed (a temperature: rise over allowed rise); 1.0 is exactly at the limit.
    pub utilisation: f64,
    /// utilisation <= 1.
    pub pass: bool,
    /// The utilisation at every speed, aligned with [`ForcedResponse::speeds_rpm`] (empty for a time-domain
    /// check).
    pub utilisations: Vec<f64>,
    /// A time-domain check's time of the peak, s (then `speed_rpm` is the reference's speed there, when
    /// recorded, else 0).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub time_s: Option<f64>,
}

/// Per speed: value, limit, utilisation.
type Row = (f64, f64, f64);

fn check(
    element: &str,
    kind: &'static str,
    criterion: &'static str,
    unit: &'static str,
    speeds: &[f64],
    rows: Vec<Row>,
) -> Option<Check> {
    // The first speed of the largest utilisation (a constant value, such as a mean torque held over the
    // range, is reported where the range starts).
    let worst = (0..rows.len()).reduce(|w, i| if rows[i].2 > rows[w].2 { i } else { w })?;
    let (value, limit, utilisation) = rows[worst];
    Some(Check {
        element: element.to_string(),
        kind,
        criterion,
        value,
        limit,
        unit,
        speed_rpm: speeds[worst],
        utilisation,
        pass: utilisation <= 1.0,
        utilisations: rows.iter().map(|r| r.2).collect(),
        time_s: None,
    })
}

/// The checks of every rated element whose series `response` holds (a series filtered out is not checked).
pub fn checks(system: &System, response: &ForcedResponse) -> Vec<Check> {
    let mut out = Vec::new();
    for e in &system.elements {
        match &e.kind {
            ElementKind::Coupling(c) => {
                let Some(rating) = &c.rating else { continue };
                let ratio = e.springs.clone().next().map_or(1.0, |s| system.springs[s].ratio);
                let rated = Rated { rating, mean_torque: c.mean_torque.as_ref(), viscous: c.damping.at(0.0), ratio };
                out.extend(coupling(&e.name, &rated, response));
            }
            ElementKind::Damper(d) => out.extend(damper(&e.name, d, response)),
            _ => {}
        }
    }
    out
}

/// Frequency of order q at `rpm` of the reference, Hz.
fn hz(q: f64, rpm: f64) -> f64 {
    q * rpm / 60.0
}

/// A rated coupling as its checks see it.
struct Rated<'a> {
    rating: &'a crate::model::flexible::Rating,
    mean_torque: Option<&'a crate::model::coupling_mean::MeanTorque>,
    /// Its viscous damping, N m s/rad.
    viscous: f64,
    /// Its speed over the reference's.
    ratio: f64,
}

impl Rated<'_> {
    /// The mean torque it carries at `rpm` of the reference, N m (0 without `mean_torques`).
    fn mean_at(&self, rpm: f64) -> f64 {
        self.mean_torque.map_or(0.0, |m| m.at(rpm * self.ratio / crate::units::RAD_S_TO_RPM))
    }
}

fn coupling(name: &str, rated: &Rated, response: &ForcedResponse) -> Vec<Check> {
    let (r, viscous, ratio) = (rated.rating, rated.viscous, rated.ratio);
    let speeds = &response.speeds_rpm;
    let per_order = |quantity: &str| -> Vec<(f64, &Vec<f64>)> {
        response
            .series
            .iter()
            .filter(|s| s.quantity == quantity && s.at == name)
            .filter_map(|s| match s.order {
                OrderKey::Order(q) => Some((q, &s.values)),
                OrderKey::Synthesis => None,
            })
            .collect()
    };
    let mut out = Vec::new();
    let torques = per_order("torque");
    let synthesis = response.find("torque", name, OrderKey::Synthesis);
    if let (Some(_), Some(synth)) = (r.vibratory_torque, synthesis) {
        let rows = (0..speeds.len())
            .map(|i| {
                let dominant =
                    torques.iter().max_by(|a, b| a.1[i].total_cmp(&b.1[i])).map_or(0.0, |(q, _)| hz(*q, speeds[i]));
                let limit = r.vibratory_limit(dominant).unwrap_or(f64::INFINITY);
                (synth.values[i], limit, synth.values[i] / limit)
            })
            .collect();
        out.extend(check(name, "coupling", "vibratory_torque", "N m", speeds, rows));
    }
    let twists = per_order("twist");
    if let (Some(allowed), false) = (r.power_loss_limit(), twists.is_empty()) {
        let rows = (0..speeds.len())
            .map(|i| {
                let mean = rated.mean_at(speeds[i]);
                let p: f64 = twists
                    .iter()
                    .map(|(q, v)| {
                        // C_Tdyn and psi at the order's frequency and the mean torque (the tables', or the
                        // constants).
                        let (c, psi) = r.at_load(hz(*q, speeds[i]), mean);
                        let eta = crate::model::flexible::loss_factor_of(psi);
                        let w = 2.0 * std::f64::consts::PI * hz(*q, speeds[i]);
                        0.5 * (w * eta * c + w * w * viscous) * v[i] * v[i]
                    })
                    .sum();
                (p, allowed, p / allowed)
            })
            .collect();
        out.extend(check(name, "coupling", "power_loss", "W", speeds, rows));
    }
    if let (Some(t_kn), Some(_)) = (r.nominal_torque, rated.mean_torque) {
        let limit = t_kn / r.temperature_factor;
        let rows = speeds
            .iter()
            .map(|&n| {
                let t = rated.mean_at(n).abs();
                (t, limit, t / limit)
            })
            .collect();
        out.extend(check(name, "coupling", "nominal_torque", "N m", speeds, rows));
    }
    if let Some(n_max) = r.max_speed {
        let n_max = n_max * crate::units::RAD_S_TO_RPM;
        let rows = speeds.iter().map(|&n| (n * ratio.abs(), n_max, n * ratio.abs() / n_max)).collect();
        out.extend(check(name, "coupling", "max_speed", "rpm", speeds, rows));
    }
    out
}

fn damper(name: &str, d: &crate::model::Damper, response: &ForcedResponse) -> Vec<Check> {
    let Some(heat) = &d.heat else { return Vec::new() };
    let Some(power) = response.find("damper_power", name, OrderKey::Synthesis) else { return Vec::new() };
    let speeds = &response.speeds_rpm;
    let mut out = Vec::new();
    if let Some(allowed) = heat.power_allowed {
        let rows = power.values.iter().map(|&p| (p, allowed, p / allowed)).collect();
        out.extend(check(name, "damper", "damper_power", "W", speeds, rows));
    }
    if let Some((t_amb, t_max, ha)) = heat.temperature_model() {
        let rows = power.values.iter().map(|&p| (t_amb + p / ha, t_max, p / ha / (t_max - t_amb))).collect();
        out.extend(check(name, "damper", "ring_temperature", "degC", speeds, rows));
    }
    out
}
