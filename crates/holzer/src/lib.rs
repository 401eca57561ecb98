//! # holzer
//!
//! Torsional vibration of rotating machinery: engines, test-cell and dynamometer drivelines, vehicle and
//! marine shafting.
//!
//! Data flows one way:
//! model file (TOML) -> [`Model`] (validated, SI units) -> [`System`] (DOFs in the reference speed frame)
//! -> analyses ([`modal`], [`campbell`]) -> result structs (plain data, serialisable). The library never
//! prints or writes files; the `holzer` command does.
//!
//! Units: SI everywhere inside (kg m^2, N m/rad, N m s/rad, rad, rad/s, Hz for frequencies, rpm only where
//! a name says `_rpm`).

pub mod campbell;
pub mod error;
pub mod excitation;
pub mod forced;
pub mod modal;
pub mod model;
pub mod places;
pub mod signal;
mod study;
pub mod system;
pub mod transient;
pub mod tree;
pub mod units;

pub use error::{Error, ModelError};
pub use model::Model;
pub use study::{Study, DEFAULT_SPEED_RPM, DEFAULT_SPEED_STEPS};
pub use system::System;
