//! Item values shared by several categories, by concern: [`scale`] (units and LSBs), [`time`], [`position`],
//! [`code`] (identities) and [`structure`] (FX chains, repetitions, extended items kept as checked bytes).
//!
//! Every value keeps the integers of the wire (so that decode then encode gives the same bytes) and converts to
//! plain units on request. Fixed-length values have `from_bytes` and `to_bytes`.

pub mod code;
pub mod position;
pub mod scale;
pub mod structure;
pub mod time;

pub use code::{AircraftAddress, Callsign, DataSource, FlightLevel, OctalCode};
pub use position::{CartesianPosition, CollimationError, PolarPosition, PolarVelocity, PolarWindow, Sector};
pub(crate) use scale::{quantise, sign_extend};
pub use scale::{
    turn_deg, FEET_PER_QUARTER_FLIGHT_LEVEL, KNOTS_PER_NM_PER_S, METRES_PER_FOOT, METRES_PER_NAUTICAL_MILE,
    SECONDS_PER_DAY, TIME_LSB_S, TIME_TICKS_PER_SECOND,
};
pub use structure::{Extended, FxSequence, Repetitive};
pub use time::{RotationPeriod, TimeOfDay, TruncatedTimeOfDay};
