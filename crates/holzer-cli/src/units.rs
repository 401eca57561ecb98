//! Speed units: the model and the library work in rad/s, the command line and the tables in rpm.

use std::f64::consts::PI;

/// A speed in rad/s times this is the speed in rpm.
pub const RAD_S_TO_RPM: f64 = 60.0 / (2.0 * PI);

/// A speed in rpm times this is the speed in rad/s.
pub const RPM_TO_RAD_S: f64 = 2.0 * PI / 60.0;
