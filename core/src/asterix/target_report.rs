//! A target report in plain units: what the estimator takes from a CAT048 or CAT001 record.

use crate::plot::{Altitude, METRES_PER_FOOT};
use azbias_asterix::item::{AircraftAddress, Callsign, DataSource, OctalCode, TimeOfDay, METRES_PER_NAUTICAL_MILE};
use azbias_asterix::{cat001, cat048, Error};

/// One target report, summarised from a CAT048 or CAT001 record.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TargetReport {
    pub source: DataSource,
    /// Seconds since midnight UTC; `None` for a CAT001 report without I001/141 or without a time reference.
    pub time_of_day_s: Option<f64>,
    /// Slant range, metres.
    pub range_m: f64,
    /// Measured azimuth, degrees clockwise from north.
    pub azimuth_deg: f64,
    /// Mode C flight level (hundreds of feet), if sent.
    pub flight_level: Option<f64>,
    /// Height measured by a 3-D radar, feet above mean sea level, if sent (CAT048 only).
    pub measured_height_ft: Option<f64>,
    pub aircraft_address: Option<AircraftAddress>,
    pub mode3a: Option<OctalCode>,
    pub track_number: Option<u16>,
    pub callsign: Option<Callsign>,
}

impl TargetReport {
    /// Needs I048/010 and I048/040; every other item is optional.
    pub fn from_cat048(record: &cat048::Record<'_>) -> Result<Self, Error> {
        let source = record.data_source().ok_or(Error::MissingItem { item: 10 })?;
        let position = record.measured_position().ok_or(Error::MissingItem { item: 40 })?;
        Ok(TargetReport {
            source,
            time_of_day_s: record.time_of_day().map(|time| time.seconds()),
            range_m: position.range_m(),
            azimuth_deg: position.azimuth_deg(),
            flight_level: record.flight_level().map(|level| level.flight_level()),
            measured_height_ft: record.measured_height().map(|height| height.feet()),
            aircraft_address: record.aircraft_address(),
            mode3a: record.mode3a(),
            track_number: record.track_number().map(|number| number.0),
            callsign: record.aircraft_identification(),
        })
    }

    /// Needs I001/010 and I001/040. CAT001 sends only the low 16 bits of the time (I001/141); they are resolved
    /// against `time_reference` (the last CAT002 time of day, or the recording's clock), else the time is `None`.
    pub fn from_cat001(record: &cat001::Record<'_>, time_reference: Option<TimeOfDay>) -> Result<Self, Error> {
        let source = record.data_source().ok_or(Error::MissingItem { item: 10 })?;
        let position = record.measured_position().ok_or(Error::MissingItem { item: 40 })?;
        let time = record
            .truncated_time()
            .zip(time_reference)
            .map(|(time, reference)| time.resolve(reference));
        Ok(TargetReport {
            source,
            time_of_day_s: time.map(|time| time.seconds()),
            range_m: position.range_m(),
            azimuth_deg: position.azimuth_deg(),
            flight_level: record.flight_level().map(|level| level.flight_level()),
            measured_height_ft: None,
            aircraft_address: None,
            mode3a: record.mode3a(),
            track_number: record.track_number(),
            callsign: None,
        })
    }

    pub fn range_nm(&self) -> f64 {
        self.range_m / METRES_PER_NAUTICAL_MILE
    }

    /// The altitude for a plot: the 3-D radar's height when measured (geometric), else the flight level
    /// (pressure).
    pub fn altitude(&self) -> Option<Altitude> {
        let measured = self.measured_height_ft.map(|feet| Altitude::Geometric {
            metres: feet * METRES_PER_FOOT,
        });
        measured.or_else(|| self.flight_level.map(Altitude::from_flight_level))
    }
}
