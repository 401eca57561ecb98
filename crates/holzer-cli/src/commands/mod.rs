//! One module per command.

pub mod bearing_table;
pub mod bearings;
pub mod calibrate;
pub mod campbell;
pub mod cases;
pub mod check;
pub mod compare;
pub mod excitation;
pub mod forced;
pub mod measured;
pub mod modes;
pub mod orders;
pub mod reconstruct;
pub mod simulate;
pub mod study;
pub mod tune;
