//! `azbias decode`: the records of ASTERIX recordings as JSON lines, or counts of what they hold.
//!
//! The decode path is [`crate::decode`] (shared with the station and the benchmark); this is the command. Each output line is one record with its
//! file offset and the values azbias uses (`cat`, `sac`, `sic`, `tod_s` always; the others where present);
//! `--raw` adds the record's bytes and every item's bytes in hex, in FSPEC order. Errors go to stderr with the file
//! and byte offset; decoding goes on after them.

use std::collections::BTreeMap;
use std::fmt;
use std::io::{self, Read, Write};
use std::path::{Path, PathBuf};
use std::process::ExitCode;

use azbias_core::asterix::{self, cat001, cat002, cat021, cat034, cat048, DataSource, Record, TimeOfDay};
use serde::Serialize;

use super::progress;
use crate::decode::{decode_file, Decoded, DecodedRecord};
use crate::recording::{self, Format, RecorderTime};

/// Arguments of `azbias decode`.
#[derive(Debug, clap::Args)]
pub struct DecodeArgs {
    /// How the files store ASTERIX; detected from their first bytes when not given.
    #[arg(long, value_enum)]
    pub format: Option<Format>,
    /// Print, per file, counts of records by category and of errors by kind instead of the records.
    #[arg(long)]
    pub stats: bool,
    /// Add each record's bytes (`record_hex`) and its items' bytes (`items`: [id, hex] pairs) to its line.
    #[arg(long, conflicts_with = "stats")]
    pub raw: bool,
    /// Say on stderr which framing detection chose for each file, and on what evidence.
    #[arg(long)]
    pub verbose: bool,
    /// Recordings: raw blocks, pcap, pcapng, FINAL, GPS or ORADIS.
    #[arg(required = true)]
    pub files: Vec<PathBuf>,
}

/// Runs `azbias decode`. Fails only when no record at all could be read.
pub fn run(args: &DecodeArgs) -> ExitCode {
    let stdout = io::stdout();
    let mut out = io::BufWriter::new(stdout.lock());
    let mut records = 0u64;
    let progress = progress::over_files(&args.files);
    let mut bytes_done = 0u64;
    for path in &args.files {
        let (file, detection) = match recording::open(path, args.format) {
            Ok(opened) => opened,
            Err(error) => {
                progress.suspend(|| eprintln!("{}: {error}", path.display()));
                continue;
            }
        };
        let file_len = file.metadata().map_or(0, |metadata| metadata.len());
        if let (true, Some(detection)) = (args.verbose, &detection) {
            eprintln!("{}: detected {detection}", path.display());
        }
        let format = super::format_to_read(path, args.format, detection.as_ref());
        let written = if args.stats {
            let stats = Stats::of(file, format, path);
            records += stats.records;
            serde_json::to_writer(&mut out, &stats)
                .map_err(io::Error::from)
                .and_then(|()| writeln!(out))
        } else {
            let mut at_offset = |offset: usize| progress.set_position(bytes_done + offset as u64);
            write_records(&mut out, file, format, path, args.raw, &mut records, &mut at_offset)
        };
        bytes_done += file_len;
        progress.set_position(bytes_done);
        if let Err(error) = written.and_then(|()| out.flush()) {
            // A closed pipe (`azbias decode f | head`) is an ordinary end; anything else is worth a word.
            if error.kind() != io::ErrorKind::BrokenPipe {
                eprintln!("writing the output: {error}");
            }
            break;
        }
    }
    progress.finish_and_clear();
    if records == 0 {
        ExitCode::FAILURE
    } else {
        ExitCode::SUCCESS
    }
}

/// Writes every record of a recording as a JSON line to `out` and its errors (a failure to read the file among
/// them) to stderr, counting the records in `written` (kept up to date even when writing fails midway, e.g. on a
/// closed pipe); `at_offset` hears each record's file offset (for progress). Fails only for writing.
pub fn write_records(
    out: &mut impl Write,
    file: impl Read,
    format: Format,
    path: &Path,
    raw: bool,
    written: &mut u64,
    at_offset: &mut impl FnMut(usize),
) -> io::Result<()> {
    let mut result = Ok(());
    let mut skipped = BTreeMap::new();
    let read = decode_file(file, format, |decoded| {
        if result.is_err() {
            return;
        }
        match decoded {
            Decoded::Record(record) => {
                *written += 1;
                at_offset(record.offset);
                result = serde_json::to_writer(&mut *out, &RecordLine::new(&record, raw))
                    .map_err(io::Error::from)
                    .and_then(|()| out.write_all(b"\n"));
            }
            Decoded::Skipped { category, .. } => *skipped.entry(category).or_default() += 1,
            Decoded::Error(error) => eprintln!("{}: {error}", path.display()),
        }
    });
    if let Err(error) = read {
        eprintln!("{}: {error}", path.display());
    }
    if !skipped.is_empty() {
        eprintln!("{}: skipped {}", path.display(), skipped_summary(&skipped));
    }
    result
}

/// `CAT008 x3, CAT062 x120`: the categories skipped and their block counts, for one summary line.
fn skipped_summary(skipped: &BTreeMap<u8, u64>) -> String {
    let parts: Vec<String> = skipped
        .iter()
        .map(|(category, blocks)| format!("CAT{category:03} x{blocks}"))
        .collect();
    format!(
        "{} blocks of categories azbias does not decode ({})",
        skipped.values().sum::<u64>(),
        parts.join(", ")
    )
}

/// One output line. `cat`, `sac`, `sic` and `tod_s` are always there (null when the record lacks them).
#[derive(Debug, Serialize)]
struct RecordLine<'a> {
    offset: usize,
    cat: u8,
    sac: Option<u8>,
    sic: Option<u8>,
    tod_s: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    truncated_tod_s: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    rho_nm: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    theta_deg: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    mode3a: Option<String>,
    #[serde(skip_serializing_if = "Option::is_none")]
    fl: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    height_ft: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    address: Option<String>,
    #[serde(skip_serializing_if = "Option::is_none")]
    track_number: Option<u16>,
    #[serde(skip_serializing_if = "Option::is_none")]
    callsign: Option<String>,
    #[serde(skip_serializing_if = "Option::is_none")]
    x_nm: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    y_nm: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    ground_speed_kt: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    heading_deg: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    msg_type: Option<u8>,
    #[serde(skip_serializing_if = "Option::is_none")]
    sector_deg: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    rotation_period_s: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    recorded_unix_s: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    recorded_tod_s: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    lat_deg: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    lon_deg: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    geometric_height_ft: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    nic: Option<u8>,
    #[serde(skip_serializing_if = "Option::is_none")]
    nacp: Option<u8>,
    #[serde(skip_serializing_if = "Option::is_none")]
    record_hex: Option<Hex<'a>>,
    #[serde(skip_serializing_if = "Option::is_none")]
    items: Option<Vec<(String, Hex<'a>)>>,
}

impl<'a> RecordLine<'a> {
    fn new(decoded: &DecodedRecord<'a>, raw: bool) -> Self {
        let record = decoded.record.raw();
        let mut line = RecordLine {
            offset: decoded.offset,
            cat: record.category(),
            sac: None,
            sic: None,
            tod_s: None,
            truncated_tod_s: None,
            rho_nm: None,
            theta_deg: None,
            mode3a: None,
            fl: None,
            height_ft: None,
            address: None,
            track_number: None,
            callsign: None,
            x_nm: None,
            y_nm: None,
            ground_speed_kt: None,
            heading_deg: None,
            msg_type: None,
            sector_deg: None,
            rotation_period_s: None,
            recorded_unix_s: None,
            recorded_tod_s: None,
            lat_deg: None,
            lon_deg: None,
            geometric_height_ft: None,
            nic: None,
            nacp: None,
            record_hex: raw.then_some(Hex(record.bytes())),
            items: raw.then(|| record.items().map(|(id, bytes)| (id.to_string(), Hex(bytes))).collect()),
        };
        match decoded.recorded {
            Some(RecorderTime::SinceUnixEpoch(time)) => line.recorded_unix_s = Some(time.as_secs_f64()),
            Some(RecorderTime::OfDay(time)) => line.recorded_tod_s = Some(time.as_secs_f64()),
            None => {}
        }
        match &decoded.record {
            Record::Cat048(record) => line.fill_cat048(record),
            Record::Cat034(record) => line.fill_cat034(record),
            Record::Cat001(record) => line.fill_cat001(record, decoded.time_reference),
            Record::Cat002(record) => line.fill_cat002(record),
            Record::Cat021(record) => line.fill_cat021(record),
        }
        line
    }

    fn source(&mut self, source: Option<DataSource>) {
        self.sac = source.map(|source| source.sac);
        self.sic = source.map(|source| source.sic);
    }

    fn polar(&mut self, range_nm: f64, azimuth_deg: f64) {
        self.rho_nm = Some(range_nm);
        self.theta_deg = Some(azimuth_deg);
    }

    fn velocity(&mut self, velocity: Option<asterix::PolarVelocity>) {
        self.ground_speed_kt = velocity.map(|velocity| velocity.ground_speed_kt());
        self.heading_deg = velocity.map(|velocity| velocity.heading_deg());
    }

    fn fill_cat048(&mut self, record: &cat048::Record<'_>) {
        self.source(record.data_source());
        self.tod_s = record.time_of_day().map(|time| time.seconds());
        if let Some(position) = record.measured_position() {
            self.polar(position.range_nm(), position.azimuth_deg());
        }
        self.mode3a = record.mode3a().map(|code| code.to_string());
        self.fl = record.flight_level().map(|level| level.flight_level());
        self.height_ft = record.measured_height().map(|height| height.feet());
        self.address = record.aircraft_address().map(|address| format!("{:06x}", address.0));
        self.track_number = record.track_number().map(|number| number.0);
        self.callsign = record.aircraft_identification().map(|callsign| callsign.to_string());
        if let Some(position) = record.calculated_position() {
            self.x_nm = Some(position.x_nm());
            self.y_nm = Some(position.y_nm());
        }
        self.velocity(record.velocity());
    }

    fn fill_cat034(&mut self, record: &cat034::Record<'_>) {
        self.service_message(
            record.data_source(),
            record.time_of_day(),
            record.message_type().map(|message| message.0),
        );
        self.sector_deg = record.sector().map(|sector| sector.azimuth_deg());
        self.rotation_period_s = record.rotation_period().map(|period| period.seconds());
    }

    /// What CAT034 and CAT002 service messages have in common besides sector and rotation period.
    fn service_message(&mut self, source: Option<DataSource>, time: Option<TimeOfDay>, message_type: Option<u8>) {
        self.source(source);
        self.tod_s = time.map(|time| time.seconds());
        self.msg_type = message_type;
    }

    fn fill_cat001(&mut self, record: &cat001::Record<'_>, time_reference: Option<TimeOfDay>) {
        self.source(record.data_source());
        let truncated = record.truncated_time();
        self.truncated_tod_s = truncated.map(|time| f64::from(time.raw) / f64::from(TimeOfDay::TICKS_PER_SECOND));
        self.tod_s = truncated
            .zip(time_reference)
            .map(|(time, reference)| time.resolve(reference).seconds());
        if let Some(position) = record.measured_position() {
            self.polar(position.range_nm(), position.azimuth_deg());
        }
        self.mode3a = record.mode3a().map(|code| code.to_string());
        self.fl = record.flight_level().map(|level| level.flight_level());
        self.track_number = record.track_number();
        if let Some(position) = record.calculated_position() {
            self.x_nm = Some(position.x_nm());
            self.y_nm = Some(position.y_nm());
        }
        self.velocity(record.velocity());
    }

    /// An ADS-B report: time of applicability for position (else of reception), the high-resolution position
    /// (else the normal one), geometric height, flight level, identity and quality.
    fn fill_cat021(&mut self, record: &cat021::Record<'_>) {
        self.source(record.data_source());
        let time = record
            .time_of_applicability_position()
            .or(record.time_of_reception_position());
        self.tod_s = time.map(|time| time.seconds());
        let position = match (record.high_resolution_position(), record.position()) {
            (Some(position), _) => Some((position.latitude_deg(), position.longitude_deg())),
            (None, Some(position)) => Some((position.latitude_deg(), position.longitude_deg())),
            (None, None) => None,
        };
        self.lat_deg = position.map(|(latitude, _)| latitude);
        self.lon_deg = position.map(|(_, longitude)| longitude);
        self.geometric_height_ft = record.geometric_height().map(|height| height.feet());
        self.fl = record.flight_level().map(|level| level.flight_level());
        self.address = record.target_address().map(|address| format!("{:06x}", address.0));
        self.callsign = record.target_identification().map(|callsign| callsign.to_string());
        let quality = record.quality_indicators();
        self.nic = quality.map(|quality| quality.nic());
        self.nacp = quality.and_then(|quality| quality.nacp());
        self.track_number = record.track_number().map(|number| number.0);
    }

    fn fill_cat002(&mut self, record: &cat002::Record<'_>) {
        self.service_message(
            record.data_source(),
            record.time_of_day(),
            record.message_type().map(|message| message.0),
        );
        self.sector_deg = record.sector().map(|sector| sector.azimuth_deg());
        self.rotation_period_s = record.rotation_period().map(|period| period.seconds());
    }
}

/// Bytes written as lowercase hex.
#[derive(Debug)]
struct Hex<'a>(&'a [u8]);

impl fmt::Display for Hex<'_> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        self.0.iter().try_for_each(|byte| write!(f, "{byte:02x}"))
    }
}

impl Serialize for Hex<'_> {
    fn serialize<S: serde::Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        serializer.collect_str(self)
    }
}

/// `--stats`: what one file holds.
#[derive(Debug, Serialize)]
struct Stats {
    file: String,
    format: String,
    records: u64,
    records_by_category: BTreeMap<u8, u64>,
    errors: u64,
    errors_by_kind: BTreeMap<String, u64>,
    /// Data blocks of categories azbias does not decode, by category (skipped, not errors).
    skipped_blocks_by_category: BTreeMap<u8, u64>,
}

impl Stats {
    fn of(file: impl Read, format: Format, path: &Path) -> Self {
        let mut stats = Stats {
            file: path.display().to_string(),
            format: format.to_string(),
            records: 0,
            records_by_category: BTreeMap::new(),
            errors: 0,
            errors_by_kind: BTreeMap::new(),
            skipped_blocks_by_category: BTreeMap::new(),
        };
        let read = decode_file(file, format, |decoded| match decoded {
            Decoded::Record(record) => {
                stats.records += 1;
                *stats
                    .records_by_category
                    .entry(record.record.raw().category())
                    .or_default() += 1;
            }
            Decoded::Skipped { category, .. } => *stats.skipped_blocks_by_category.entry(category).or_default() += 1,
            Decoded::Error(error) => {
                eprintln!("{}: {error}", path.display());
                stats.errors += 1;
                *stats.errors_by_kind.entry(error.kind).or_default() += 1;
            }
        });
        if let Err(error) = read {
            eprintln!("{}: {error}", path.display());
        }
        stats
    }
}
