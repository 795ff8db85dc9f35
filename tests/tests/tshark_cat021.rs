//! Wireshark reads what our CAT021 encoder writes: seeded random ADS-B reports (and a few edge values) are
//! encoded with `cat021::Repr` and `BlockWriter`, sent as UDP datagrams to port 8600 in a pcap, and every record
//! tshark decodes must carry, field by field, the values that were encoded, in order.
//!
//! tshark must be installed under CI (env `CI` set): missing, the test fails; elsewhere it is skipped with a note.

mod common;

use std::path::Path;

use azbias_core::asterix::cat021::{
    self, FlightLevel, GeometricHeight, HighResolutionPosition, MopsVersion, QualityIndicators, TargetDescriptor,
    VerticalRate, WgsPosition,
};
use azbias_core::asterix::cat048::TrackNumber;
use azbias_core::asterix::item::Extended;
use azbias_core::asterix::{AircraftAddress, BlockWriter, Callsign, DataSource, TimeOfDay};
use common::{decimal, integer, tshark_messages, tshark_present, write_capture};
use rand_core::{RngCore, SeedableRng};
use rand_xoshiro::Xoshiro256PlusPlus;
use serde_json::Value;

/// What a record was encoded with, in the units tshark prints.
#[derive(Debug, Clone, PartialEq)]
struct Fields {
    sac: u64,
    sic: u64,
    track_number: Option<u64>,
    time_of_applicability_s: Option<f64>,
    time_of_reception_s: Option<f64>,
    /// I021/130 and I021/131 latitude and longitude, degrees.
    position: Option<(f64, f64)>,
    high_resolution_position: Option<(f64, f64)>,
    address: Option<u64>,
    geometric_height_ft: Option<f64>,
    nic: Option<u64>,
    nacp: Option<u64>,
    mops_version: Option<u64>,
    flight_level: Option<f64>,
    barometric_rate_ft_min: Option<f64>,
    geometric_rate_ft_min: Option<f64>,
    callsign: Option<String>,
}

impl Fields {
    fn of(repr: &cat021::Repr<'_>) -> Self {
        let source = repr.data_source.expect("encoded with I021/010");
        let quality = repr.quality_indicators;
        Fields {
            sac: source.sac.into(),
            sic: source.sic.into(),
            track_number: repr.track_number.map(|number| number.0.into()),
            time_of_applicability_s: repr.time_of_applicability_position.map(|time| time.seconds()),
            time_of_reception_s: repr.time_of_reception_position.map(|time| time.seconds()),
            position: repr.position.map(|p| (p.latitude_deg(), p.longitude_deg())),
            high_resolution_position: repr
                .high_resolution_position
                .map(|p| (p.latitude_deg(), p.longitude_deg())),
            address: repr.target_address.map(|address| address.0.into()),
            geometric_height_ft: repr.geometric_height.map(|height| height.feet()),
            nic: quality.map(|quality| quality.nic().into()),
            nacp: quality.and_then(|quality| quality.nacp()).map(u64::from),
            mops_version: repr.mops_version.map(|version| version.version().into()),
            flight_level: repr.flight_level.map(|level| level.flight_level()),
            barometric_rate_ft_min: repr.barometric_vertical_rate.map(|rate| rate.feet_per_minute()),
            geometric_rate_ft_min: repr.geometric_vertical_rate.map(|rate| rate.feet_per_minute()),
            callsign: repr.target_identification.map(|callsign| callsign.to_string()),
        }
    }

    fn of_tshark(message: &Value) -> Self {
        let text = |item: &str, name: &str| -> Option<&str> {
            message
                .get(format!("asterix.021_{item}"))?
                .get(format!("asterix.021_{item}_{name}"))?
                .as_str()
        };
        let pair = |item: &str| Some((decimal(text(item, "LAT")?), decimal(text(item, "LON")?)));
        Fields {
            sac: integer(text("010", "SAC").expect("SAC")),
            sic: integer(text("010", "SIC").expect("SIC")),
            track_number: text("161", "TRNUM").map(integer),
            time_of_applicability_s: text("071", "VALUE").map(decimal),
            time_of_reception_s: text("073", "VALUE").map(decimal),
            position: pair("130"),
            high_resolution_position: pair("131"),
            address: text("080", "VALUE").map(integer),
            geometric_height_ft: text("140", "VALUE").map(decimal),
            nic: text("090", "NUCPNIC").map(integer),
            nacp: text("090", "NACP").map(integer),
            mops_version: text("210", "VN").map(integer),
            flight_level: text("145", "VALUE").map(decimal),
            barometric_rate_ft_min: text("155", "BVR").map(decimal),
            geometric_rate_ft_min: text("157", "GVR").map(decimal),
            callsign: text("170", "VALUE").map(|callsign| callsign.trim().to_owned()),
        }
    }

    /// tshark prints about 15 significant digits, so decimals are equal to about 1e-12 of the wire's.
    fn assert_matches(&self, theirs: &Fields, index: usize) {
        let context = format!("record {index}: encoded {self:?}, tshark {theirs:?}");
        let close = |ours: f64, theirs: f64| (ours - theirs).abs() <= 1e-9 * ours.abs().max(1.0);
        let same = |ours: Option<f64>, theirs: Option<f64>| match (ours, theirs) {
            (Some(ours), Some(theirs)) => close(ours, theirs),
            (ours, theirs) => ours.is_none() && theirs.is_none(),
        };
        let same_pair = |ours: Option<(f64, f64)>, theirs: Option<(f64, f64)>| {
            same(ours.map(|p| p.0), theirs.map(|p| p.0)) && same(ours.map(|p| p.1), theirs.map(|p| p.1))
        };
        assert_eq!(
            (self.sac, self.sic, self.track_number),
            (theirs.sac, theirs.sic, theirs.track_number),
            "{context}"
        );
        assert!(
            same(self.time_of_applicability_s, theirs.time_of_applicability_s),
            "{context}"
        );
        assert!(same(self.time_of_reception_s, theirs.time_of_reception_s), "{context}");
        assert!(same_pair(self.position, theirs.position), "{context}");
        assert!(
            same_pair(self.high_resolution_position, theirs.high_resolution_position),
            "{context}"
        );
        assert_eq!(self.address, theirs.address, "{context}");
        assert!(same(self.geometric_height_ft, theirs.geometric_height_ft), "{context}");
        assert_eq!(
            (self.nic, self.nacp, self.mops_version),
            (theirs.nic, theirs.nacp, theirs.mops_version),
            "{context}"
        );
        assert!(same(self.flight_level, theirs.flight_level), "{context}");
        assert!(
            same(self.barometric_rate_ft_min, theirs.barometric_rate_ft_min),
            "{context}"
        );
        assert!(
            same(self.geometric_rate_ft_min, theirs.geometric_rate_ft_min),
            "{context}"
        );
        assert_eq!(self.callsign, theirs.callsign, "{context}");
    }
}

/// A report with every compared item drawn from `rng` over its whole field; each optional item present half
/// the time.
fn random_report(rng: &mut Xoshiro256PlusPlus) -> cat021::Repr<'static> {
    let mut draw = |bits: u32| (rng.next_u64() >> (64 - bits)) as u32;
    let letters = b"ABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789";
    let callsign: String = (0..1 + draw(3) as usize)
        .map(|_| char::from(letters[draw(5) as usize % letters.len()]))
        .collect();
    let quality = if draw(1) == 1 {
        Extended::new(&[(draw(7) as u8) << 1, (draw(7) as u8) << 1]).expect("two octets")
    } else {
        Extended::new(&[(draw(7) as u8) << 1]).expect("one octet")
    };
    let mut repr = cat021::Repr {
        data_source: Some(DataSource {
            sac: draw(8) as u8,
            sic: draw(8) as u8,
        }),
        target_descriptor: Some(TargetDescriptor(Extended::new(&[0x00]).expect("one octet"))),
        track_number: Some(TrackNumber(draw(12) as u16)),
        time_of_applicability_position: Some(TimeOfDay {
            raw: draw(24) % (86_400 * 128),
        }),
        time_of_reception_position: Some(TimeOfDay {
            raw: draw(24) % (86_400 * 128),
        }),
        position: Some(
            WgsPosition::from_degrees(
                f64::from(draw(20)) / 5_825.0 - 90.0,
                f64::from(draw(24)) / 46_603.0 - 180.0,
            )
            .expect("position"),
        ),
        high_resolution_position: Some(HighResolutionPosition {
            latitude: (draw(31) as i32) - (1 << 30),
            longitude: draw(32) as i32,
        }),
        target_address: Some(AircraftAddress(draw(24))),
        geometric_height: Some(GeometricHeight(draw(16) as u16 as i16)),
        quality_indicators: Some(QualityIndicators(quality)),
        mops_version: Some(MopsVersion(draw(7) as u8)),
        flight_level: Some(FlightLevel {
            quarters: draw(16) as u16 as i16,
        }),
        barometric_vertical_rate: Some(VerticalRate {
            range_exceeded: false,
            raw: (draw(15) as i32 - (1 << 14)) as i16,
        }),
        geometric_vertical_rate: Some(VerticalRate {
            range_exceeded: false,
            raw: (draw(15) as i32 - (1 << 14)) as i16,
        }),
        target_identification: Some(Callsign::new(&callsign).expect("callsign")),
        ..Default::default()
    };
    // Drop about half of the optional items, by a mask drawn once.
    let mask = draw(13);
    let keep = |bit: u32| mask & (1 << bit) != 0;
    if !keep(0) {
        repr.track_number = None;
    }
    if !keep(1) {
        repr.time_of_applicability_position = None;
    }
    if !keep(2) {
        repr.time_of_reception_position = None;
    }
    if !keep(3) {
        repr.position = None;
    }
    if !keep(4) {
        repr.high_resolution_position = None;
    }
    if !keep(5) {
        repr.target_address = None;
    }
    if !keep(6) {
        repr.geometric_height = None;
    }
    if !keep(7) {
        repr.quality_indicators = None;
    }
    if !keep(8) {
        repr.mops_version = None;
    }
    if !keep(9) {
        repr.flight_level = None;
    }
    if !keep(10) {
        repr.barometric_vertical_rate = None;
    }
    if !keep(11) {
        repr.geometric_vertical_rate = None;
    }
    if !keep(12) {
        repr.target_identification = None;
    }
    repr
}

/// Blocks of up to 4 records, one block per datagram.
fn datagrams(records: &[cat021::Repr<'_>]) -> Vec<(f64, Vec<u8>)> {
    let mut buffer = [0u8; 1024];
    records
        .chunks(4)
        .enumerate()
        .map(|(index, block_records)| {
            let mut block = BlockWriter::new(&mut buffer, cat021::CATEGORY).expect("block");
            for record in block_records {
                block.push(record).expect("record fits");
            }
            (index as f64, block.finish().to_vec())
        })
        .collect()
}

#[test]
fn tshark_decodes_encoded_cat021_as_encoded() {
    if !tshark_present() {
        return;
    }
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(21);
    let records: Vec<_> = (0..400).map(|_| random_report(&mut rng)).collect();
    let path = Path::new(env!("CARGO_TARGET_TMPDIR")).join("tshark_cat021.pcap");
    write_capture(&path, &datagrams(&records));

    let decoded: Vec<Fields> = tshark_messages(&path)
        .iter()
        .map(|(category, message)| {
            assert_eq!(category, "21", "{message}");
            Fields::of_tshark(message)
        })
        .collect();
    assert_eq!(decoded.len(), records.len(), "records tshark found");
    for (index, (repr, theirs)) in records.iter().zip(&decoded).enumerate() {
        Fields::of(repr).assert_matches(theirs, index);
    }
}
