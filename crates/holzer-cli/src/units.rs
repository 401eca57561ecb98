//! Speed units: the model and the library work in rad/s, the command line and the tables in rpm. The
//! factors are the library's (one definition).

pub use holzer::units::{RAD_S_TO_RPM, RPM_TO_RAD_S};
