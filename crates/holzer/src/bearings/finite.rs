//! A finite-length bearing in closed form: Butenschoen's (1976) fits of the rotation and squeeze Sommerfeld
//! numbers, as implemented in MBDyn's `module-hydrodynamic_plain_bearing` (R. Resch); coefficients and
//! formulas from ../shared/notes/bearings.md section 2.4, where the fits were checked against Butenschoen's
//! tables (rotation within 6.8 % and 2.4 deg over B/d 1/8 .. 1 and eps 0.1 .. 0.99; squeeze within 4.5 %).
//!
//! With b = B/d, psi = 2C/d and the effective speed w_res = w_journal + w_bearing - 2 d delta/dt (delta the angle
//! of the line of centres), the film force on the bearing is the rotation part So_D B d eta |w_res| / psi^2 at
//! the angle delta - beta sign(w_res) plus the squeeze part So_V B d eta (d eps/dt) / psi^2 along delta. The two
//! parts are superposed, each with its own cavitation zone: conservative in force while the film separates,
//! within about 30 % while it approaches (notes, same section).
//!
//! Quasi-static balance (film force on the bearing = the load W on it) is then explicit: the tangential part
//! of W fixes w_res, the rest of the radial part the squeeze rate.

use std::f64::consts::PI;

/// Butenschoen's coefficients a1 .. a9 for b = B/d.
fn coefficients(b: f64) -> [f64; 9] {
    let (b2, b3, b4) = (b * b, b * b * b, b * b * b * b);
    [
        1.1642 - 1.9456 * b + 7.1161 * b2 - 10.1073 * b3 + 5.0141 * b4,
        -1.000026 - 0.023634 * b - 0.4215 * b2 - 0.038817 * b3 - 0.090551 * b4,
        1.152624 - 0.104565 * b,
        -2.5905 + 0.798745 * b,
        8.73393 - 2.3291 * b,
        -13.3414 + 3.424337 * b,
        6.6294 - 1.591732 * b,
        0.70038 + 3.2415 * b - 12.2486 * b2 + 18.895 * b3 - 9.3561 * b4,
        -0.999935 + 0.0157434 * b - 0.74224 * b2 + 0.42278 * b3 - 0.368928 * b4,
    ]
}

/// Rotation: the Sommerfeld number So_D = F psi^2 / (B d eta w) and the attitude angle beta (rad) at
/// eccentricity `eps` (0 <= eps < 1) for b = B/d.
pub fn rotation(b: f64, eps: f64) -> (f64, f64) {
    rotation_with(&coefficients(b), b, eps)
}

fn rotation_with(a: &[f64; 9], b: f64, eps: f64) -> (f64, f64) {
    let e = eps.abs();
    let e2 = e * e;
    let so = b * b * e * (PI * PI * (1.0 - e2) + 16.0 * e2).sqrt() / (2.0 * (1.0 - e2).powi(2)) * a[0] * (e - 1.0)
        / (a[1] + e);
    let beta = (PI * (1.0 - e2).sqrt() / (2.0 * e.max(1e-300))).atan()
        * (a[2] + a[3] * e + a[4] * e2 + a[5] * e2 * e + a[6] * e2 * e2);
    (so, beta)
}

/// Squeeze: So_V = F psi^2 / (B d eta d eps/dt) at eccentricity `eps` carrying the sign of d eps/dt (positive:
/// approaching).
pub fn squeeze(b: f64, eps: f64) -> f64 {
    squeeze_with(&coefficients(b), b, eps)
}

fn squeeze_with(a: &[f64; 9], b: f64, eps: f64) -> f64 {
    let e2 = eps * eps;
    let s = (1.0 - e2).sqrt();
    4.0 * b * b / ((1.0 - e2) * (1.0 - e2) * s)
        * ((PI / 2.0 - 0.5 * eps.acos()) * (1.0 + 2.0 * e2) + 1.5 * eps * s)
        * a[7]
        * (1.0 - eps)
        / (-a[8] - eps)
}

/// d eps/dt (1/s, eps in units of the radial clearance, bearing-fixed frame) of a journal at `eps` turning at
/// `omega` (rad/s) in a fixed bearing, whose film carries the load `w` (N, on the bearing). `k` = B d eta /
/// psi^2 (N s), `b` = B/d.
pub fn rate_for_load(eps: [f64; 2], w: [f64; 2], omega: f64, k: f64, b: f64) -> [f64; 2] {
    Film::new(b).rate_for_load(eps, w, omega, k)
}

/// Butenschoen's fits for one B/d, its coefficients formed once (an orbit evaluates the balance thousands
/// of times).
#[derive(Clone, Copy, Debug)]
pub struct Film {
    b: f64,
    a: [f64; 9],
}

impl Film {
    /// The fits for b = B/d.
    pub fn new(b: f64) -> Film {
        Film { b, a: coefficients(b) }
    }

    /// As [`rate_for_load`].
    pub fn rate_for_load(&self, eps: [f64; 2], w: [f64; 2], omega: f64, k: f64) -> [f64; 2] {
        let e_raw = (eps[0] * eps[0] + eps[1] * eps[1]).sqrt();
        // The line of centres as its unit vector (no angle needed); at the centre it is undefined and the
        // steady attitude there is 90 deg ahead of the load.
        let (e, cd, sd) = if e_raw < 1e-9 {
            let (s, c) = (w[1].atan2(w[0]) + PI / 2.0 * omega.signum()).sin_cos();
            (1e-9, c, s)
        } else {
            (e_raw, eps[0] / e_raw, eps[1] / e_raw)
        };
        balance(self, e, cd, sd, w, omega, k)
    }
}

/// The explicit balance at eccentricity `e` along (cd, sd).
fn balance(f: &Film, e: f64, cd: f64, sd: f64, w: [f64; 2], omega: f64, k: f64) -> [f64; 2] {
    let b = f.b;
    let w_r = w[0] * cd + w[1] * sd;
    let w_t = -w[0] * sd + w[1] * cd;
    let (so_d, beta) = rotation_with(&f.a, b, e);
    let (sb, cb) = beta.sin_cos();
    let w_res = -w_t / (so_d * k * sb);
    let f_v = w_r - so_d * k * w_res.abs() * cb;
    let so_v = squeeze_with(&f.a, b, e.copysign(f_v));
    let e_dot = f_v / (k * so_v);
    let delta_dot = 0.5 * (omega - w_res);
    [e_dot * cd - e * delta_dot * sd, e_dot * sd + e * delta_dot * cd]
}
