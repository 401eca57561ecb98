//! One module per command.

pub mod campbell;
pub mod check;
pub mod excitation;
pub mod forced;
pub mod modes;
pub mod simulate;
