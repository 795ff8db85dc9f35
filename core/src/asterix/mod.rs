//! The ASTERIX codec (the crate `azbias-asterix`, re-exported whole) and [`TargetReport`], the estimator's
//! summary of a CAT048 or CAT001 record in plain units, which lives here because it speaks in the core's
//! [`crate::plot::Altitude`].

pub use azbias_asterix::*;

mod target_report;

pub use target_report::TargetReport;
