//! Plots: what one radar measured of one aircraft at one instant.

use crate::geo::{Geodetic, LocalFrame};
use crate::math::{atan2, sqrt, wrap_two_pi};

/// Feet to metres (exact, international foot).
pub use azbias_asterix::item::METRES_PER_FOOT;

/// One radar plot. Azimuth is clockwise from true north in the radar site's local horizontal plane, as the
/// radar measured it: still carrying the radar's bias (`bias = measured azimuth - true azimuth`).
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Plot {
    /// Index of the radar in the problem's radar list.
    pub radar: u8,
    /// Seconds of day; a caller spanning midnight continues past 86 400 s so that times stay monotonic.
    pub time_s: f64,
    /// Slant range (m).
    pub range_m: f64,
    /// Measured azimuth (rad), in [0, 2 pi).
    pub azimuth_rad: f64,
    pub altitude: Option<Altitude>,
}

impl Plot {
    /// The plot of a position report (ADS-B) for a [`crate::radar::SensorKind::PositionReference`] with index
    /// `radar` whose site's frame is `site`: the slant range and azimuth of `position` from the site, and its
    /// height above the ellipsoid. The problem recovers the exact point from the three.
    pub fn at_position(radar: u8, site: &LocalFrame, position: &Geodetic, time_s: f64) -> Plot {
        let enu = site.enu_from_geodetic(position);
        Plot {
            radar,
            time_s,
            range_m: sqrt(enu.x * enu.x + enu.y * enu.y + enu.z * enu.z),
            azimuth_rad: wrap_two_pi(atan2(enu.x, enu.y)),
            altitude: Some(Altitude::Geometric {
                metres: position.height_m,
            }),
        }
    }
}

/// An altitude that came with a plot.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub enum Altitude {
    /// Mode C: barometric altitude in the standard atmosphere. It differs from the height above the ellipsoid by
    /// tens to hundreds of metres (weather, geoid), so the estimator fits an offset per aircraft.
    Pressure { metres: f64 },
    /// Height measured by a 3-D radar, taken as height above the ellipsoid.
    Geometric { metres: f64 },
}

impl Altitude {
    /// Mode C flight level (hundreds of feet) as a pressure altitude.
    pub fn from_flight_level(flight_level: f64) -> Self {
        Altitude::Pressure {
            metres: flight_level * 100.0 * METRES_PER_FOOT,
        }
    }

    pub fn metres(&self) -> f64 {
        match *self {
            Altitude::Pressure { metres } | Altitude::Geometric { metres } => metres,
        }
    }
}
