//! Throughput of the `azbias decode` path on a large capture: pcap -> Ethernet/IPv4/UDP -> data blocks -> checked
//! records (`decode_recording`), and the same plus the JSON lines the command prints (`write_records`).
//!
//! The capture is synthesised: the paper-size simulated scenario (four radars, three aircraft) repeated hour after
//! hour until it holds `RECORDS` records: CAT048 target reports shaped like the sample's Mode S reports (about 50
//! bytes, up to 12 items: the recording encoder's and velocity, track status, communications) in blocks of up to
//! 1 400 bytes per radar, each block followed by a CAT034 north marker of its radar; one block per datagram to UDP
//! port 8600. It is also written to `target/tmp/decode_bench.pcap` so that peer decoders can be timed on the same
//! file.
//!
//! `cargo bench -p azbias --bench decode`

use std::path::Path;
use std::time::Duration;

use azbias::cli::decode::write_records;
use azbias::decode::{decode_recording, Decoded};
use azbias::recording;
use azbias::recording::write::{self, UdpCapture};
use azbias_core::asterix::cat034::{self, MessageType};
use azbias_core::asterix::cat048::{self, Communications, TrackStatus};
use azbias_core::asterix::item::Extended;
use azbias_core::asterix::{BlockWriter, DataSource, EncodeRecord, PolarVelocity, TimeOfDay};
use azbias_core::sim::{PaperScenario, SimPlot};
use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use rand_core::SeedableRng;
use rand_xoshiro::Xoshiro256PlusPlus;

const RECORDS: usize = 1_000_000;
/// Records per block, as a radar fills a datagram.
const BLOCK_CAPACITY: usize = 1_400;
const SECONDS_PER_HOUR: f64 = 3600.0;
/// 2026-01-01T00:00:00Z.
const CAPTURE_DAY: Duration = Duration::from_secs(1_767_225_600);

/// A CAT048 report of a simulated plot `hour` hours later, with the items a Mode S radar sends beside those of
/// the recording's encoder.
fn target_report(plot: &SimPlot, hour: usize, index: usize) -> cat048::Repr<'static> {
    let mut later = *plot;
    later.plot.time_s += hour as f64 * SECONDS_PER_HOUR;
    let source = DataSource {
        sac: 25,
        sic: 200 + plot.plot.radar,
    };
    cat048::Repr {
        velocity: Some(PolarVelocity::from_speed_heading(430.0, (index % 360) as f64).expect("velocity")),
        track_status: Some(TrackStatus(Extended::new(&[0x40, 0x00]).expect("I048/170"))),
        communications: Some(Communications { raw: 0x20F5 }),
        ..write::target_report(source, &later).expect("plot encodes")
    }
}

fn north_marker(radar: u8, time_s: f64) -> cat034::Repr<'static> {
    cat034::Repr {
        data_source: Some(DataSource {
            sac: 25,
            sic: 200 + radar,
        }),
        message_type: Some(MessageType::NORTH_MARKER),
        time_of_day: Some(TimeOfDay::from_seconds(time_s).expect("time of day")),
        ..Default::default()
    }
}

/// Writes blocks as UDP datagrams of a pcap, one block per datagram.
struct CaptureWriter {
    capture: UdpCapture<Vec<u8>>,
    buffer: Vec<u8>,
}

impl CaptureWriter {
    fn new() -> Self {
        CaptureWriter {
            capture: UdpCapture::new(Vec::new()).expect("pcap header"),
            buffer: vec![0; BLOCK_CAPACITY],
        }
    }

    fn write_block<R: EncodeRecord>(&mut self, records: &[R], time_s: f64) {
        let mut block = BlockWriter::new(&mut self.buffer, R::CATEGORY).expect("block");
        for record in records {
            block.push(record).expect("record fits");
        }
        let timestamp = CAPTURE_DAY + Duration::from_secs_f64(time_s);
        self.capture.write(timestamp, block.finish()).expect("packet");
    }
}

/// The capture and how many records it holds.
fn synthetic_capture() -> (Vec<u8>, usize) {
    let scenario = PaperScenario::paper_size().expect("paper-size scenario");
    let mut plots = Vec::new();
    let summary = scenario.run(&mut Xoshiro256PlusPlus::seed_from_u64(1), |plot| plots.push(plot));
    assert_eq!(summary.expect("simulation runs").plots, plots.len());

    let mut capture = CaptureWriter::new();
    // Per radar, the reports waiting for their block; after each full block the radar sends a north marker.
    let mut pending: Vec<Vec<cat048::Repr<'static>>> = vec![Vec::new(); 256];
    let mut records = 0;
    'hours: for hour in 0.. {
        for (index, plot) in plots.iter().enumerate() {
            if records >= RECORDS {
                break 'hours;
            }
            let time_s = plot.plot.time_s + hour as f64 * SECONDS_PER_HOUR;
            let report = target_report(plot, hour, index);
            let waiting = &mut pending[usize::from(plot.plot.radar)];
            let waiting_len: usize = waiting.iter().map(cat048::Repr::buffer_len).sum();
            if 3 + waiting_len + report.buffer_len() > BLOCK_CAPACITY {
                capture.write_block(waiting, time_s);
                waiting.clear();
                capture.write_block(&[north_marker(plot.plot.radar, time_s)], time_s);
                records += 1;
            }
            waiting.push(report);
            records += 1;
        }
    }
    let last_time_s = plots.last().map_or(0.0, |plot| plot.plot.time_s);
    for waiting in pending.iter().filter(|waiting| !waiting.is_empty()) {
        capture.write_block(waiting, last_time_s);
    }
    (capture.capture.into_inner(), records)
}

fn decode_benchmarks(criterion: &mut Criterion) {
    let (capture, records) = synthetic_capture();
    let path = Path::new(env!("CARGO_TARGET_TMPDIR")).join("decode_bench.pcap");
    std::fs::write(&path, &capture).expect("bench capture written");
    eprintln!("{}: {records} records, {} bytes", path.display(), capture.len());

    let mut group = criterion.benchmark_group("decode");
    group.sample_size(10);
    group.throughput(Throughput::Elements(records as u64));
    group.bench_function("records", |bench| {
        bench.iter(|| {
            let mut count = 0usize;
            decode_recording(&capture, recording::Format::Pcap, |decoded| {
                if let Decoded::Record(_) = decoded {
                    count += 1;
                }
            });
            assert_eq!(count, records);
        })
    });
    group.bench_function("json_lines", |bench| {
        bench.iter(|| {
            let mut written = 0;
            write_records(
                &mut std::io::sink(),
                capture.as_slice(),
                recording::Format::Pcap,
                &path,
                false,
                &mut written,
                &mut |_offset| {},
            )
            .expect("sink");
            assert_eq!(written, records as u64);
        })
    });
    group.finish();
}

criterion_group!(benches, decode_benchmarks);
criterion_main!(benches);
