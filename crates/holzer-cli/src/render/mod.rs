//! Turning results into text, CSV and pictures.

pub mod orders_plot;
pub mod output;
pub mod plot;
pub mod table;
