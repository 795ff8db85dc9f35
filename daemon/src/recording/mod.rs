//! Recordings of ASTERIX traffic: files of data blocks as radar recorders and packet captures store them.
//!
//! A recording is read from memory in one piece (recordings are small next to memory, and offsets into one slice
//! make every error point at the exact byte). [`read`] yields [`Chunk`]s: the file offset of an ASTERIX payload
//! (one or more data blocks), the recorder's time stamp where the format has one, and the payload itself. The
//! payload is not parsed here; [`crate::decode`] hands it to the codec.
//!
//! Damage does not end a reading: the reader reports a [`RecordingError`] at the offset of the bad structure,
//! looks for the next position where two consecutive frames are well formed (one frame, if it ends exactly at the
//! end of the file) and resumes there. Two frames, because a single random length field "fits" far too often.
//!
//! Formats (see docs of [`Format`] and ASTERIX.md "Carriage"): raw blocks, ORADIS, FINAL and GPS recorder files,
//! and classic pcap or pcapng captures (Ethernet, Linux SLL, raw IP or BSD loopback links; IPv4/IPv6 UDP) whose
//! UDP payloads are either data blocks or ORADIS frames.

mod final_;
mod gps;
mod oradis;
mod pcap;
mod raw;
mod stream;

use std::fmt;
use std::time::Duration;

use self::stream::FramedStream;

/// How a recording stores its ASTERIX data blocks.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, clap::ValueEnum)]
pub enum Format {
    /// Data blocks back to back (`.ast`, `.raw`).
    Raw,
    /// Each data block prefixed by an ORADIS header: u16 byte count (header included), u32 time of day in ms.
    Oradis,
    /// FINAL recorder: u16 length, 6 more header bytes with a time of day in 10 ms, the blocks, `A5A5A5A5`.
    Final,
    /// GPS recorder: a 2200-byte file header, then each block followed by a 10-byte trailer holding the time.
    Gps,
    /// Classic pcap whose UDP payloads are data blocks.
    Pcap,
    /// Classic pcap whose UDP payloads are ORADIS frames.
    PcapOradis,
    /// pcapng whose UDP payloads are data blocks.
    Pcapng,
    /// pcapng whose UDP payloads are ORADIS frames.
    PcapngOradis,
}

impl Format {
    /// Recognises a recording by its first bytes: capture files by their magic number, recorder formats by a run
    /// of consecutive well-formed frames at the start. `None` when nothing fits.
    pub fn detect(bytes: &[u8]) -> Option<Format> {
        if let Some(capture) = pcap::detect(bytes) {
            return Some(capture);
        }
        // The FINAL trailer is the most specific test. Raw blocks come next: three good blocks from byte 0 are
        // rarely anything else, while the GPS test looks only past a 2200-byte header, where a long raw
        // recording can by chance hold three block-plus-10-byte runs.
        if FramedStream::new(bytes, final_::FinalFraming).starts_well() {
            Some(Format::Final)
        } else if FramedStream::new(bytes, raw::RawFraming).starts_well() {
            Some(Format::Raw)
        } else if gps::looks_like_gps(bytes) {
            Some(Format::Gps)
        } else if FramedStream::new(bytes, oradis::OradisFraming).starts_well() {
            Some(Format::Oradis)
        } else {
            None
        }
    }
}

impl fmt::Display for Format {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        use clap::ValueEnum;
        match self.to_possible_value() {
            Some(value) => f.write_str(value.get_name()),
            None => write!(f, "{self:?}"),
        }
    }
}

/// When the recorder (or the capturing host) stamped a payload.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum RecorderTime {
    /// Since 1970-01-01T00:00:00Z (pcap, pcapng).
    SinceUnixEpoch(Duration),
    /// Since the recorder's midnight (FINAL, GPS, ORADIS).
    OfDay(Duration),
}

/// One ASTERIX payload found in a recording.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Chunk<'a> {
    /// File offset of the payload's first byte.
    pub offset: usize,
    pub time: Option<RecorderTime>,
    /// One or more ASTERIX data blocks (not yet checked).
    pub payload: &'a [u8],
}

/// A damaged part of a recording.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[error("byte {offset}: {kind}{}", match resumed_at {
    Some(at) => format!(" (resumed at byte {at})"),
    None => " (nothing readable after it)".to_owned(),
})]
pub struct RecordingError {
    /// File offset of the structure that is damaged.
    pub offset: usize,
    pub kind: ErrorKind,
    /// Where reading went on, if it could.
    pub resumed_at: Option<usize>,
}

/// What is wrong at a [`RecordingError`]'s offset.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[non_exhaustive]
pub enum ErrorKind {
    #[error("{what} needs {needed} bytes, only {available} left")]
    Truncated {
        what: &'static str,
        needed: usize,
        available: usize,
    },
    #[error("{what} length {length} is less than the minimum {minimum}")]
    LengthTooShort {
        what: &'static str,
        length: usize,
        minimum: usize,
    },
    #[error("FINAL trailer is {found:02X?}, expected [A5, A5, A5, A5]")]
    FinalTrailer { found: [u8; 4] },
    #[error("ORADIS byte count {count} is too small for the data block of {block_len} bytes it carries")]
    OradisCount { count: usize, block_len: usize },
    #[error("capture: {0}")]
    Capture(String),
    #[error("capture link type {0} is not supported (Ethernet, Linux SLL, raw IP, BSD loopback are)")]
    UnsupportedLinkType(String),
    #[error("packet: {0}")]
    Packet(String),
    #[error("IP fragment: reassembly is not supported")]
    IpFragment,
}

impl ErrorKind {
    /// A short stable name, to count errors by kind.
    pub fn name(&self) -> &'static str {
        match self {
            ErrorKind::Truncated { .. } => "truncated",
            ErrorKind::LengthTooShort { .. } => "length_too_short",
            ErrorKind::FinalTrailer { .. } => "final_trailer",
            ErrorKind::OradisCount { .. } => "oradis_count",
            ErrorKind::Capture(_) => "capture",
            ErrorKind::UnsupportedLinkType(_) => "unsupported_link_type",
            ErrorKind::Packet(_) => "packet",
            ErrorKind::IpFragment => "ip_fragment",
        }
    }
}

/// Every payload of a recording, and every damaged part, in file order.
pub fn read(bytes: &[u8], format: Format) -> Chunks<'_> {
    Chunks(match format {
        Format::Raw => Inner::Raw(FramedStream::new(bytes, raw::RawFraming)),
        Format::Oradis => Inner::Oradis(FramedStream::new(bytes, oradis::OradisFraming)),
        Format::Final => Inner::Final(FramedStream::new(bytes, final_::FinalFraming)),
        Format::Gps => Inner::Gps(gps::GpsReader::new(bytes)),
        Format::Pcap => Inner::Capture(pcap::Capture::classic(bytes, pcap::Payload::Blocks)),
        Format::PcapOradis => Inner::Capture(pcap::Capture::classic(bytes, pcap::Payload::Oradis)),
        Format::Pcapng => Inner::Capture(pcap::Capture::next_generation(bytes, pcap::Payload::Blocks)),
        Format::PcapngOradis => Inner::Capture(pcap::Capture::next_generation(bytes, pcap::Payload::Oradis)),
    })
}

/// The iterator [`read`] returns.
#[derive(Debug)]
pub struct Chunks<'a>(Inner<'a>);

#[derive(Debug)]
enum Inner<'a> {
    Raw(FramedStream<'a, raw::RawFraming>),
    Oradis(FramedStream<'a, oradis::OradisFraming>),
    Final(FramedStream<'a, final_::FinalFraming>),
    Gps(gps::GpsReader<'a>),
    Capture(pcap::Capture<'a>),
}

impl<'a> Iterator for Chunks<'a> {
    type Item = Result<Chunk<'a>, RecordingError>;

    fn next(&mut self) -> Option<Self::Item> {
        match &mut self.0 {
            Inner::Raw(stream) => stream.next(),
            Inner::Oradis(stream) => stream.next(),
            Inner::Final(stream) => stream.next(),
            Inner::Gps(reader) => reader.next(),
            Inner::Capture(capture) => capture.next(),
        }
    }
}

/// Big-endian unsigned integer of the first `N` bytes (`N` <= 8).
fn be_uint<const N: usize>(bytes: [u8; N]) -> u64 {
    bytes.iter().fold(0, |value, &byte| value << 8 | u64::from(byte))
}

/// The first `N` bytes of `bytes` at `at`, if there are that many.
fn bytes_at<const N: usize>(bytes: &[u8], at: usize) -> Option<[u8; N]> {
    bytes.get(at..at.checked_add(N)?)?.try_into().ok()
}
