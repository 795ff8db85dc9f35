//! Recordings of ASTERIX traffic: files of data blocks as radar recorders and packet captures store them.
//!
//! The readers work on bytes in memory (offsets into one slice make every error point at the exact byte).
//! [`read`] yields [`Chunk`]s: the file offset of an ASTERIX payload (one or more data blocks), the recorder's time
//! stamp where the format has one, and the payload itself. The payload is not parsed here; [`crate::decode`] hands
//! it to the codec. [`read_file`] runs the same readers over a file in windows, in bounded memory, with the same
//! result (see `windowed` for how).
//!
//! Damage does not end a reading: the reader reports a [`RecordingError`] at the offset of the bad structure,
//! looks for the next position where two consecutive frames are well formed (one frame, if it ends exactly at the
//! end of the file) and resumes there. Two frames, because a single random length field "fits" far too often.
//!
//! Formats (see docs of [`Format`] and ASTERIX.md "Carriage"): raw blocks, ORADIS, FINAL and GPS recorder files,
//! and classic pcap or pcapng captures (Ethernet, Linux SLL, raw IP or BSD loopback links; IPv4/IPv6 UDP) whose
//! UDP payloads are either data blocks or ORADIS frames.
//!
//! Writing is in [`write`](mod@write) (simulated plots as CAT048, raw and pcap recordings) and [`multiplex`] (records into
//! blocks and payloads).

mod final_;
mod gps;
pub mod multiplex;
mod oradis;
mod pcap;
mod raw;
mod stream;
mod windowed;
pub mod write;

use std::fmt;
use std::time::Duration;

use self::stream::FramedStream;
pub use self::windowed::{open, read_file, WINDOW};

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
    /// Recognises a recording; `None` when nothing fits. See [`Format::detect_explained`].
    pub fn detect(bytes: &[u8]) -> Option<Format> {
        Format::detect_explained(bytes).map(|detection| detection.format)
    }

    /// Recognises a recording and says why. Capture files are recognised by their magic number. For the
    /// recorder formats (FINAL, raw, GPS, ORADIS) each candidate framing reads all of `bytes` (the commands pass
    /// a file's first [`WINDOW`], [`open`]: the whole of most files, ample evidence for the rest), and the one under
    /// which the most bytes are well-formed ASTERIX wins: frames that chain to the end, whose payloads are data
    /// blocks of decoded categories whose records all decode. The first plausible frame is not enough: a GPS
    /// file's 2200-byte 0xCD header reads as one raw block of category 205, the rest as garbage. On a tie the
    /// more specific framing wins (FINAL, then raw, GPS, ORADIS).
    pub fn detect_explained(bytes: &[u8]) -> Option<Detection> {
        if let Some(capture) = pcap::detect(bytes) {
            return Some(Detection {
                format: capture,
                evidence: None,
                file_len: bytes.len(),
            });
        }
        let candidates = [Format::Final, Format::Raw, Format::Gps, Format::Oradis];
        let mut best: Option<Detection> = None;
        for format in candidates {
            let evidence = Evidence::of(bytes, format);
            let better = best
                .as_ref()
                .and_then(|best| best.evidence)
                .is_none_or(|best| evidence.asterix_bytes > best.asterix_bytes);
            if evidence.asterix_bytes > 0 && better {
                best = Some(Detection {
                    format,
                    evidence: Some(evidence),
                    file_len: bytes.len(),
                });
            }
        }
        best
    }
}

/// Which framing detection chose, and on what evidence.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Detection {
    pub format: Format,
    /// What the framing made of the file; `None` for a capture recognised by its magic number.
    pub evidence: Option<Evidence>,
    file_len: usize,
}

impl fmt::Display for Detection {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let Some(evidence) = self.evidence else {
            return write!(f, "{}: recognised by its magic number", self.format);
        };
        write!(
            f,
            "{}: {} of {} bytes are well-formed ASTERIX in {} of {} frames ({} damaged parts{}); categories",
            self.format,
            evidence.asterix_bytes,
            self.file_len,
            evidence.asterix_frames,
            evidence.frames,
            evidence.damaged,
            if evidence.reaches_end {
                ", frames chain to the end"
            } else {
                ""
            },
        )?;
        for category in (0..=255u8).filter(|&category| evidence.has_category(category)) {
            write!(f, " {category:03}")?;
        }
        write!(f, ", {} data sources", evidence.sources)
    }
}

/// What one candidate framing makes of a whole file.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Evidence {
    /// Frames read (payloads delivered).
    pub frames: usize,
    /// Frames whose payload is data blocks of decoded categories whose every record decodes.
    pub asterix_frames: usize,
    /// Payload bytes of those frames.
    pub asterix_bytes: usize,
    /// Damaged parts the reader had to skip.
    pub damaged: usize,
    /// No damaged part follows the last frame: the frames chain to the end of the file.
    pub reaches_end: bool,
    /// Decoded categories seen in well-formed payloads (bit per category).
    categories: [u64; 4],
    /// Distinct SAC/SIC pairs seen, up to `Evidence::MAX_SOURCES`.
    pub sources: usize,
}

impl Evidence {
    /// More distinct data sources than this are not counted: a recording of real radars has a few.
    const MAX_SOURCES: usize = 64;

    fn of(bytes: &[u8], format: Format) -> Evidence {
        let mut evidence = Evidence {
            frames: 0,
            asterix_frames: 0,
            asterix_bytes: 0,
            damaged: 0,
            reaches_end: false,
            categories: [0; 4],
            sources: 0,
        };
        let mut sources = std::collections::HashSet::new();
        for chunk in read(bytes, format) {
            let Ok(chunk) = chunk else {
                evidence.damaged += 1;
                evidence.reaches_end = false;
                continue;
            };
            evidence.frames += 1;
            evidence.reaches_end = true;
            if let Some(categories) = asterix_payload(chunk.payload, &mut sources, Self::MAX_SOURCES) {
                evidence.asterix_frames += 1;
                evidence.asterix_bytes += chunk.payload.len();
                for (word, bits) in evidence.categories.iter_mut().zip(categories) {
                    *word |= bits;
                }
            }
        }
        evidence.sources = sources.len();
        evidence
    }

    pub fn has_category(&self, category: u8) -> bool {
        self.categories[usize::from(category / 64)] & (1 << (category % 64)) != 0
    }
}

/// The categories (bit per category) of a payload made of data blocks that chain exactly to its end, each of a
/// decoded category with every record decoding; `None` otherwise. Adds the data sources seen to `sources`.
fn asterix_payload(
    payload: &[u8],
    sources: &mut std::collections::HashSet<(u8, u8)>,
    max_sources: usize,
) -> Option<[u64; 4]> {
    use azbias_core::asterix::{blocks, Record};
    let mut categories = [0u64; 4];
    for block in blocks(payload) {
        let block = block.ok()?;
        for record in block.records() {
            let record = record.ok()?;
            let source = match &record {
                Record::Cat001(record) => record.data_source(),
                Record::Cat002(record) => record.data_source(),
                Record::Cat021(record) => record.data_source(),
                Record::Cat034(record) => record.data_source(),
                Record::Cat048(record) => record.data_source(),
            };
            if let Some(source) = source.filter(|_| sources.len() < max_sources) {
                sources.insert((source.sac, source.sic));
            }
        }
        let category = block.category();
        categories[usize::from(category / 64)] |= 1 << (category % 64);
    }
    (categories != [0; 4]).then_some(categories)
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

impl Chunks<'_> {
    /// Where reading must start again, if a step so far depended on where the bytes end: a frame cut short by
    /// the end, a frame ending exactly at it, a search for a place to resume that reached it. Over a window of
    /// a longer file such a step may have gone otherwise on the whole file; a wider window must redo it.
    fn restart(&self) -> Option<usize> {
        match &self.0 {
            Inner::Raw(stream) => stream.restart(),
            Inner::Oradis(stream) => stream.restart(),
            Inner::Final(stream) => stream.restart(),
            Inner::Gps(reader) => reader.restart(),
            Inner::Capture(capture) => capture.restart(),
        }
    }

    /// The parts of the bytes (file headers) that a window starting after them must be given again, so that the
    /// reader knows what it knew: the GPS file header, the pcap file header, pcapng's section and interfaces.
    fn context(&self) -> Vec<std::ops::Range<usize>> {
        match &self.0 {
            Inner::Raw(_) | Inner::Oradis(_) | Inner::Final(_) => Vec::new(),
            Inner::Gps(reader) => reader.context(),
            Inner::Capture(capture) => capture.context(),
        }
    }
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
