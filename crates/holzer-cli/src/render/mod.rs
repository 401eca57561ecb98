//! Turning results into text, CSV and pictures.

pub mod bearings_plot;
pub mod campbell_plot;
pub mod chart;
pub mod compare_plot;
pub mod mode_plot;
pub mod model_edit;
pub mod orders_plot;
pub mod output;
pub mod plot;
pub mod report;
pub mod study_plot;
pub mod table;
pub mod tune_plot;
