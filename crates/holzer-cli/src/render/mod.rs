//! Turning results into text, CSV and pictures.

pub mod output;
pub mod plot;
pub mod table;
