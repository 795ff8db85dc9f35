//! Wireshark reads what our CAT048 encoder writes: simulated plots (and a few edge values) are encoded with
//! `cat048::Repr` and `BlockWriter`, sent as UDP datagrams to port 8600 (Wireshark's ASTERIX port) in a pcap, and
//! every record tshark decodes must carry the values that were encoded, in order.
//!
//! tshark 4.0 decodes I048/090 as unsigned, so a negative flight level comes out wrong there; the flight levels
//! encoded here are non-negative for that reason (our own decoder's negative levels are tested in core).
//!
//! tshark must be installed under CI (env `CI` set): missing, the test fails; elsewhere it is skipped with a note.

mod common;

use std::path::Path;

use azbias_core::asterix::cat048::{self, TrackNumber};
use azbias_core::asterix::item::METRES_PER_NAUTICAL_MILE;
use azbias_core::asterix::{
    AircraftAddress, BlockWriter, Callsign, DataSource, FlightLevel, OctalCode, PolarPosition, TimeOfDay,
};
use azbias_core::plot::{Altitude, METRES_PER_FOOT};
use azbias_core::sim::DemoScenario;
use common::{decimal, integer, tshark_messages, tshark_present, write_capture};
use rand_core::SeedableRng;
use rand_xoshiro::Xoshiro256PlusPlus;
use serde_json::Value;

/// What a record was encoded with, in the units tshark prints.
#[derive(Debug, Clone)]
struct Encoded {
    sac: u8,
    sic: u8,
    time_of_day_s: f64,
    rho_nm: f64,
    theta_deg: f64,
    /// The 12-bit code (tshark prints it in decimal).
    mode3a: Option<u16>,
    flight_level: Option<f64>,
    address: Option<u32>,
    callsign: Option<String>,
    track_number: Option<u16>,
}

impl Encoded {
    /// tshark prints 15 significant digits, so the values are equal to about 1e-12 of the wire's.
    fn assert_matches(&self, decoded: &Encoded, index: usize) {
        let context = format!("record {index}: encoded {self:?}, tshark {decoded:?}");
        let close = |ours: f64, theirs: f64| (ours - theirs).abs() <= 1e-9 * ours.abs().max(1.0);
        assert_eq!((self.sac, self.sic), (decoded.sac, decoded.sic), "{context}");
        assert!(close(self.time_of_day_s, decoded.time_of_day_s), "{context}");
        assert!(close(self.rho_nm, decoded.rho_nm), "{context}");
        assert!(close(self.theta_deg, decoded.theta_deg), "{context}");
        assert_eq!(self.mode3a, decoded.mode3a, "{context}");
        match (self.flight_level, decoded.flight_level) {
            (Some(ours), Some(theirs)) => assert!(close(ours, theirs), "{context}"),
            (ours, theirs) => assert_eq!(ours, theirs, "{context}"),
        }
        assert_eq!(self.address, decoded.address, "{context}");
        assert_eq!(self.callsign, decoded.callsign, "{context}");
        assert_eq!(self.track_number, decoded.track_number, "{context}");
    }

    /// The values as the wire holds them: read back from the typed items that were encoded.
    fn of(repr: &cat048::Repr<'_>) -> Self {
        let source = repr.data_source.expect("encoded with I048/010");
        let position = repr.measured_position.expect("encoded with I048/040");
        Encoded {
            sac: source.sac,
            sic: source.sic,
            time_of_day_s: repr.time_of_day.expect("encoded with I048/140").seconds(),
            rho_nm: position.range_nm(),
            theta_deg: position.azimuth_deg(),
            mode3a: repr.mode3a.map(|code| code.code),
            flight_level: repr.flight_level.map(|level| level.flight_level()),
            address: repr.aircraft_address.map(|address| address.0),
            callsign: repr
                .aircraft_identification
                .map(|callsign| String::from_utf8_lossy(&callsign.ascii()).into()),
            track_number: repr.track_number.map(|number| number.0),
        }
    }
}

/// The demo scenario's plots (three radars, one aircraft, about 570 plots) as CAT048 records.
fn simulated_records() -> Vec<cat048::Repr<'static>> {
    let scenario = DemoScenario::demo().expect("demo scenario");
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(48);
    let mut records = Vec::new();
    let summary = scenario
        .run(&mut rng, |simulated| {
            let plot = simulated.plot;
            let flight_level = match plot.altitude {
                Some(Altitude::Pressure { metres }) => Some(metres / METRES_PER_FOOT / 100.0),
                _ => None,
            };
            records.push(cat048::Repr {
                data_source: Some(DataSource {
                    sac: 25,
                    sic: 10 + plot.radar,
                }),
                time_of_day: Some(TimeOfDay::from_seconds(plot.time_s).expect("time of day")),
                measured_position: Some(
                    PolarPosition::from_range_azimuth(
                        plot.range_m / METRES_PER_NAUTICAL_MILE,
                        plot.azimuth_rad.to_degrees(),
                    )
                    .expect("position in range"),
                ),
                mode3a: simulated.mode3a.map(OctalCode::new),
                flight_level: flight_level.map(|level| FlightLevel::from_flight_level(level).expect("flight level")),
                aircraft_address: simulated.mode_s_address.map(AircraftAddress),
                aircraft_identification: Some(Callsign::new("AZB1234").expect("callsign")),
                track_number: Some(TrackNumber(records.len() as u16 & TrackNumber::MASK)),
                ..Default::default()
            });
        })
        .expect("simulation runs");
    assert_eq!(summary.plots, records.len());
    records
}

/// Values at the edges of their fields.
fn edge_records() -> Vec<cat048::Repr<'static>> {
    let edge =
        |time_s: f64, rho_nm: f64, theta_deg: f64, code: u16, level: f64, address: u32, callsign: &str| cat048::Repr {
            data_source: Some(DataSource { sac: 255, sic: 0 }),
            time_of_day: Some(TimeOfDay::from_seconds(time_s).expect("time of day")),
            measured_position: Some(PolarPosition::from_range_azimuth(rho_nm, theta_deg).expect("position")),
            mode3a: Some(OctalCode::new(code)),
            flight_level: Some(FlightLevel::from_flight_level(level).expect("flight level")),
            aircraft_address: Some(AircraftAddress(address)),
            aircraft_identification: Some(Callsign::new(callsign).expect("callsign")),
            track_number: Some(TrackNumber(TrackNumber::MASK)),
            ..Default::default()
        };
    vec![
        edge(0.0, 0.0, 0.0, 0, 0.0, 0, "A"),
        edge(
            86_399.9921875,
            255.99609375,
            359.994506835937,
            0o7777,
            2047.75,
            0xFF_FFFF,
            "ZZZZ9999",
        ),
        edge(43_200.5, 0.00390625, 180.0, 0o1200, 0.25, 0x80_0000, "0 1 2 3"),
    ]
}

/// Blocks of up to 5 records, datagrams of one or two blocks, each at the time of its first record.
fn datagrams(records: &[cat048::Repr<'_>]) -> Vec<(f64, Vec<u8>)> {
    let mut buffer = [0u8; 1024];
    let mut datagrams = Vec::new();
    let mut datagram = Vec::new();
    for (index, block_records) in records.chunks(5).enumerate() {
        let mut block = BlockWriter::new(&mut buffer, cat048::CATEGORY).expect("block");
        for record in block_records {
            block.push(record).expect("record fits");
        }
        datagram.extend_from_slice(block.finish());
        if index % 2 == 1 || index == records.len().div_ceil(5) - 1 {
            let time_of_day = block_records[0].time_of_day.expect("time").seconds();
            datagrams.push((time_of_day, std::mem::take(&mut datagram)));
        }
    }
    datagrams
}

fn field<'a>(message: &'a Value, item: &str, name: &str) -> Option<&'a str> {
    message
        .get(format!("asterix.048_{item}"))?
        .get(format!("asterix.048_{item}_{name}"))?
        .as_str()
}

/// Every CAT048 record tshark decodes in the capture, in order, in the shape of [`Encoded`].
fn tshark_records(path: &Path) -> Vec<Encoded> {
    let mut records = Vec::new();
    for (category, message) in tshark_messages(path) {
        assert_eq!(category, "48", "{message}");
        let message = &message;
        let text = |item: &str, name: &str| {
            field(message, item, name).unwrap_or_else(|| panic!("no {item}_{name} in {message}"))
        };
        records.push(Encoded {
            sac: integer(text("010", "SAC")) as u8,
            sic: integer(text("010", "SIC")) as u8,
            time_of_day_s: decimal(text("140", "VALUE")),
            rho_nm: decimal(text("040", "RHO")),
            theta_deg: decimal(text("040", "THETA")),
            mode3a: field(message, "070", "MODE3A").map(|code| integer(code) as u16),
            flight_level: field(message, "090", "FL").map(decimal),
            address: field(message, "220", "VALUE").map(|address| integer(address) as u32),
            callsign: field(message, "240", "VALUE").map(str::to_owned),
            track_number: field(message, "161", "TRN").map(|number| integer(number) as u16),
        });
    }
    records
}

#[test]
fn tshark_decodes_encoded_cat048_as_encoded() {
    if !tshark_present() {
        return;
    }
    let mut records = edge_records();
    records.extend(simulated_records());
    assert!(
        records.len() > 500,
        "the demo scenario gives hundreds of plots, got {}",
        records.len()
    );
    let path = Path::new(env!("CARGO_TARGET_TMPDIR")).join("tshark_cat048.pcap");
    write_capture(&path, &datagrams(&records));

    let encoded: Vec<Encoded> = records.iter().map(Encoded::of).collect();
    let decoded = tshark_records(&path);
    assert_eq!(decoded.len(), encoded.len(), "records tshark found");
    for (index, (ours, theirs)) in encoded.iter().zip(&decoded).enumerate() {
        ours.assert_matches(theirs, index);
    }
}
