//! # holzer
//!
//! Torsional vibration of rotating machinery: engines, test-cell and dynamometer drivelines, vehicle and
//! marine shafting.
//!
//! Start at [`Study`]: it reads a model file once and runs every analysis on it.
//!
//! ```no_run
//! let study = holzer::Study::from_file("examples/cold-test.toml")?;
//! let modes = study.modes(&holzer::modal::ModalOptions::default())?;
//! let campbell = study.campbell(&holzer::campbell::CampbellOptions::default())?;
//! let forced = study.forced(&holzer::forced::ForcedOptions::default().speeds_rpm(1100.0, 2400.0, 10.0))?;
//! println!("{}", serde_json::to_string(&modes).unwrap()); // as `holzer modes --format json` prints it
//! # Ok::<(), holzer::Error>(())
//! ```
//!
//! Data flows one way, each layer using only those below it (docs/architecture.md):
//! model file (TOML) -> [`Model`] (validated, SI units) -> [`System`] (DOFs in the reference speed frame,
//! the element table) -> [`places`] (what can be read where) -> analyses ([`modal`], [`campbell`],
//! [`excitation`], [`forced`], [`transient`], [`signal`]) -> result structs (plain data, serialisable)
//! -> [`Study`]. The library never prints or writes files; the `holzer` command does.
//!
//! Units: SI everywhere inside (kg m^2, N m/rad, N m s/rad, rad, rad/s, Hz for frequencies, rpm only where
//! a name says `_rpm`).

pub mod bearings;
pub mod calibrate;
pub mod campbell;
pub mod cases;
pub mod error;
pub mod excitation;
pub mod forced;
pub mod frame;
pub mod modal;
pub mod model;
pub mod places;
pub mod signal;
pub mod study;
pub mod system;
pub mod transient;
pub mod tree;
pub mod tune;
pub mod units;
pub mod variants;

pub use error::{Error, ModelError};
pub use model::Model;
pub use study::Study;
pub use system::System;
