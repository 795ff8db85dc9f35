//! Decoding speed of CAT048: data blocks -> checked records -> measured positions, over a synthetic recording of
//! Mode S target reports shaped like the sample's (20 items, about 45 bytes each).
//!
//! `cargo bench -p azbias-asterix --bench asterix_decode`

use azbias_asterix::{
    blocks, cat048, AircraftAddress, BlockWriter, Callsign, DataSource, FlightLevel, OctalCode, PolarPosition,
    PolarVelocity, Record, TimeOfDay,
};
use criterion::{criterion_group, criterion_main, Criterion, Throughput};

const RECORDS: usize = 100_000;
/// A UDP datagram's worth of records per block, as radars send them.
const BLOCK_CAPACITY: usize = 1_400;

fn synthetic_recording() -> Vec<u8> {
    let callsign = Callsign::new("DLH65A").unwrap();
    let descriptor = cat048::TargetDescriptor(azbias_asterix::item::Extended::new(&[0xa0]).unwrap());
    let track_status = cat048::TrackStatus(azbias_asterix::item::Extended::new(&[0x40, 0x00]).unwrap());
    let mut recording = Vec::new();
    let mut block_buf = [0u8; BLOCK_CAPACITY];
    let mut written = 0;
    while written < RECORDS {
        let mut block = BlockWriter::new(&mut block_buf, cat048::CATEGORY).unwrap();
        while written < RECORDS {
            let index = written as f64;
            let repr = cat048::Repr {
                data_source: Some(DataSource { sac: 25, sic: 201 }),
                time_of_day: Some(TimeOfDay::from_seconds(27_000.0 + index * 0.01).unwrap()),
                target_descriptor: Some(descriptor),
                measured_position: Some(
                    PolarPosition::from_range_azimuth(20.0 + (index * 0.37) % 230.0, (index * 7.1) % 360.0).unwrap(),
                ),
                mode3a: Some(OctalCode::new(0o1000 + (written % 512) as u16)),
                flight_level: Some(FlightLevel::from_flight_level((written % 400) as f64).unwrap()),
                aircraft_address: Some(AircraftAddress(0x3c_0000 + written as u32 % 0x1_0000)),
                aircraft_identification: Some(callsign),
                track_number: Some(cat048::TrackNumber((written % 4096) as u16)),
                velocity: Some(PolarVelocity::from_speed_heading(430.0, (index * 3.3) % 360.0).unwrap()),
                track_status: Some(track_status),
                communications: Some(cat048::Communications { raw: 0x20f5 }),
                ..Default::default()
            };
            if block.len() + repr.buffer_len() > BLOCK_CAPACITY {
                break;
            }
            block.push(&repr).unwrap();
            written += 1;
        }
        recording.extend_from_slice(block.finish());
    }
    recording
}

fn decode_all(recording: &[u8]) -> f64 {
    let mut range_sum = 0.0;
    for block in blocks(recording) {
        for record in block.unwrap().records() {
            if let Ok(Record::Cat048(record)) = record {
                if let Some(position) = record.measured_position() {
                    range_sum += position.range_m();
                }
            }
        }
    }
    range_sum
}

fn bench_decode(c: &mut Criterion) {
    let recording = synthetic_recording();
    let mut group = c.benchmark_group("asterix_decode");
    group.throughput(Throughput::Elements(RECORDS as u64));
    group.bench_function("cat048_target_reports", |b| {
        b.iter(|| decode_all(std::hint::black_box(&recording)))
    });
    group.finish();
}

criterion_group!(benches, bench_decode);
criterion_main!(benches);
