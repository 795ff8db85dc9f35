//! Packet captures (classic pcap and pcapng) of ASTERIX over UDP.
//!
//! `pcap-file` splits the capture into packets, `etherparse` digs the UDP payload out of each (Ethernet, Linux
//! SLL, raw IP, BSD loopback; IPv4 or IPv6). Every UDP datagram is taken for ASTERIX: ports vary by site. Other
//! packets (ARP, TCP, ...) are passed over without a word, as every capture has some.

use std::cell::Cell;
use std::ops::Range;
use std::time::Duration;

use etherparse::{SlicedPacket, TransportSlice};
use pcap_file::pcap::{PcapHeader, PcapParser, RawPcapPacket};
use pcap_file::pcapng::PcapNgParser;
use pcap_file::{DataLink, Endianness, PcapError, TsResolution};

use self::pcapng::NextGenerationPackets;
use super::oradis::OradisFraming;
use super::stream::FramedStream;
use super::{Chunk, ErrorKind, Format, RecorderTime, RecordingError};

mod pcapng;

/// What the UDP payloads hold.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum Payload {
    /// One or more data blocks.
    Blocks,
    /// One or more ORADIS frames, each with its own time stamp (which then replaces the capture's).
    Oradis,
}

/// Classic pcap magic numbers, as the first four bytes appear in the file (both byte orders, µs and ns).
const CLASSIC_MAGICS: [[u8; 4]; 4] = [
    [0xD4, 0xC3, 0xB2, 0xA1],
    [0xA1, 0xB2, 0xC3, 0xD4],
    [0x4D, 0x3C, 0xB2, 0xA1],
    [0xA1, 0xB2, 0x3C, 0x4D],
];
/// The pcapng section header block type (a palindrome, so the same in both byte orders).
const SECTION_HEADER: [u8; 4] = [0x0A, 0x0D, 0x0D, 0x0A];

/// A capture format if `bytes` starts with a capture magic number; ORADIS payloads are told apart from data blocks
/// by the first UDP payload.
pub(super) fn detect(bytes: &[u8]) -> Option<Format> {
    let magic: [u8; 4] = bytes.get(..4)?.try_into().ok()?;
    let classic = if CLASSIC_MAGICS.contains(&magic) {
        true
    } else if magic == SECTION_HEADER {
        false
    } else {
        return None;
    };
    let mut datagrams = if classic {
        Datagrams::classic(bytes)
    } else {
        Datagrams::next_generation(bytes)
    };
    let first_payload = datagrams
        .find_map(Result::ok)
        .map(|chunk| chunk.payload)
        .unwrap_or_default();
    let oradis = FramedStream::new(first_payload, OradisFraming).starts_well()
        && !FramedStream::new(first_payload, super::raw::RawFraming).starts_well();
    Some(match (classic, oradis) {
        (true, false) => Format::Pcap,
        (true, true) => Format::PcapOradis,
        (false, false) => Format::Pcapng,
        (false, true) => Format::PcapngOradis,
    })
}

/// The payloads of a capture: UDP payloads, or the ORADIS frames inside them.
#[derive(Debug)]
pub(super) struct Capture<'a> {
    datagrams: Datagrams<'a>,
    payload: Payload,
    oradis_frames: Option<FramedStream<'a, OradisFraming>>,
}

impl<'a> Capture<'a> {
    pub fn classic(bytes: &'a [u8], payload: Payload) -> Self {
        Capture {
            datagrams: Datagrams::classic(bytes),
            payload,
            oradis_frames: None,
        }
    }

    pub fn next_generation(bytes: &'a [u8], payload: Payload) -> Self {
        Capture {
            datagrams: Datagrams::next_generation(bytes),
            payload,
            oradis_frames: None,
        }
    }
}

impl Capture<'_> {
    /// Where a longer window must start again (see [`super::Chunks::restart`]). The ORADIS frames inside a
    /// datagram end with the datagram, never with the bytes.
    pub fn restart(&self) -> Option<usize> {
        self.datagrams.restart()
    }

    /// The file's header blocks, which a window starting later must be given again.
    pub fn context(&self) -> Vec<Range<usize>> {
        self.datagrams.context()
    }
}

impl<'a> Iterator for Capture<'a> {
    type Item = Result<Chunk<'a>, RecordingError>;

    fn next(&mut self) -> Option<Self::Item> {
        loop {
            if let Some(frame) = self.oradis_frames.as_mut().and_then(Iterator::next) {
                return Some(frame);
            }
            let datagram = self.datagrams.next()?;
            match (self.payload, datagram) {
                (Payload::Oradis, Ok(udp)) => {
                    self.oradis_frames = Some(FramedStream::within(udp.payload, udp.offset, OradisFraming));
                }
                (_, other) => return Some(other),
            }
        }
    }
}

/// UDP payloads of a capture, stamped with the capture time.
#[derive(Debug)]
enum Datagrams<'a> {
    Classic(ClassicPackets<'a>),
    NextGeneration(NextGenerationPackets<'a>),
    /// The file header is unreadable: one error, then nothing. `cut_short` when the bytes end inside it.
    Unreadable {
        error: Option<RecordingError>,
        cut_short: bool,
    },
}

impl<'a> Datagrams<'a> {
    fn classic(bytes: &'a [u8]) -> Self {
        match ClassicPackets::new(bytes) {
            Ok(packets) => Datagrams::Classic(packets),
            Err(error) => Datagrams::Unreadable {
                error: Some(error),
                cut_short: bytes.len() < CLASSIC_FILE_HEADER,
            },
        }
    }

    fn next_generation(bytes: &'a [u8]) -> Self {
        match PcapNgParser::new(bytes) {
            Ok((rest, parser)) => {
                Datagrams::NextGeneration(NextGenerationPackets::new(bytes, bytes.len() - rest.len(), parser))
            }
            Err(error) => Datagrams::Unreadable {
                error: Some(unreadable_header("pcapng section header", &error)),
                cut_short: matches!(error, PcapError::IncompleteBuffer),
            },
        }
    }

    fn restart(&self) -> Option<usize> {
        match self {
            Datagrams::Classic(packets) => packets.restart,
            Datagrams::NextGeneration(packets) => packets.restart(),
            Datagrams::Unreadable { cut_short, .. } => cut_short.then_some(0),
        }
    }

    fn context(&self) -> Vec<Range<usize>> {
        match self {
            Datagrams::Classic(_) => std::iter::once(0..CLASSIC_FILE_HEADER).collect(),
            Datagrams::NextGeneration(packets) => packets.context(),
            Datagrams::Unreadable { .. } => Vec::new(),
        }
    }
}

impl<'a> Iterator for Datagrams<'a> {
    type Item = Result<Chunk<'a>, RecordingError>;

    fn next(&mut self) -> Option<Self::Item> {
        loop {
            let packet = match self {
                Datagrams::Classic(packets) => packets.next()?,
                Datagrams::NextGeneration(packets) => packets.next()?,
                Datagrams::Unreadable { error, .. } => return error.take().map(Err),
            };
            let packet = match packet {
                Ok(packet) => packet,
                Err(error) => return Some(Err(error)),
            };
            match udp_payload(&packet) {
                Ok(Some(chunk)) => return Some(Ok(chunk)),
                Ok(None) => continue,
                Err(kind) => {
                    return Some(Err(RecordingError {
                        offset: packet.record,
                        kind,
                        resumed_at: Some(packet.next),
                    }))
                }
            }
        }
    }
}

/// One captured link-layer frame.
#[derive(Debug)]
struct Packet<'a> {
    /// File offsets of the capture record (or block) holding the frame, and of the one after it.
    record: usize,
    next: usize,
    datalink: DataLink,
    data: &'a [u8],
    /// File offset of `data`.
    data_offset: usize,
    time: Option<Duration>,
}

fn unreadable_header(what: &str, error: &pcap_file::PcapError) -> RecordingError {
    RecordingError {
        offset: 0,
        kind: ErrorKind::Capture(format!("{what}: {error}")),
        resumed_at: None,
    }
}

/// Classic pcap: a 24-byte file header, then records of a 16-byte header and the packet.
#[derive(Debug)]
struct ClassicPackets<'a> {
    file: &'a [u8],
    position: usize,
    parser: PcapParser,
    /// Set when a decision depended on where the bytes end (see [`super::Chunks::restart`]).
    saw_end: Cell<bool>,
    /// The position of the first step that saw the end.
    restart: Option<usize>,
}

const CLASSIC_FILE_HEADER: usize = 24;
const CLASSIC_RECORD_HEADER: usize = 16;
/// The largest packet a record may plausibly hold: tcpdump's snapshot length limit for any link type.
const MAX_PACKET: u32 = 262_144;

impl<'a> ClassicPackets<'a> {
    fn new(file: &'a [u8]) -> Result<Self, RecordingError> {
        let (rest, parser) = PcapParser::new(file).map_err(|error| unreadable_header("pcap file header", &error))?;
        let header = parser.header();
        if link_layer(header.datalink).is_none() {
            let kind = ErrorKind::UnsupportedLinkType(format!("{:?}", header.datalink));
            return Err(RecordingError {
                offset: 0,
                kind,
                resumed_at: None,
            });
        }
        Ok(ClassicPackets {
            file,
            position: file.len() - rest.len(),
            parser,
            saw_end: Cell::new(false),
            restart: None,
        })
    }

    /// The record at `at`, if its header is plausible: its lengths agree and its time stamp is a valid fraction.
    fn record_at(&self, at: usize) -> Result<(usize, RawPcapPacket<'a>), ErrorKind> {
        let header: PcapHeader = self.parser.header();
        let (rest, record) = self.parser.next_raw_packet(&self.file[at..]).map_err(|error| {
            if matches!(error, PcapError::IncompleteBuffer) {
                self.saw_end.set(true);
            }
            ErrorKind::Capture(format!("pcap record: {error}"))
        })?;
        let fraction_limit = match header.ts_resolution {
            TsResolution::MicroSecond => 1_000_000,
            TsResolution::NanoSecond => 1_000_000_000,
        };
        if record.incl_len > record.orig_len || record.incl_len > MAX_PACKET.max(header.snaplen) {
            return Err(ErrorKind::Capture(format!(
                "pcap record: captured length {} exceeds the original length {} or the snapshot length {}",
                record.incl_len, record.orig_len, header.snaplen
            )));
        }
        if record.ts_frac >= fraction_limit {
            return Err(ErrorKind::Capture(format!(
                "pcap record: time stamp fraction {} too large",
                record.ts_frac
            )));
        }
        Ok((self.file.len() - rest.len(), record))
    }

    fn resumable_at(&self, at: usize) -> bool {
        if self.implausible_header(at) {
            return false;
        }
        match self.record_at(at) {
            Ok((next, _)) if next == self.file.len() => {
                self.saw_end.set(true);
                true
            }
            Ok((next, _)) => !self.implausible_header(next) && self.record_at(next).is_ok(),
            Err(_) => false,
        }
    }

    /// Whether the record header at `at` fails [`ClassicPackets::record_at`]'s checks whatever follows it. Damage
    /// is mostly garbage lengths far beyond the bytes at hand: looking at the header first keeps the search for a
    /// place to resume from depending on the bytes' end (a window's) for them.
    fn implausible_header(&self, at: usize) -> bool {
        let header = self.parser.header();
        let Some(fields) = super::bytes_at::<CLASSIC_RECORD_HEADER>(self.file, at) else {
            return false;
        };
        let field = |index: usize| {
            let bytes = [fields[index], fields[index + 1], fields[index + 2], fields[index + 3]];
            match header.endianness {
                Endianness::Big => u32::from_be_bytes(bytes),
                Endianness::Little => u32::from_le_bytes(bytes),
            }
        };
        let (ts_frac, incl_len, orig_len) = (field(4), field(8), field(12));
        let fraction_limit = match header.ts_resolution {
            TsResolution::MicroSecond => 1_000_000,
            TsResolution::NanoSecond => 1_000_000_000,
        };
        incl_len > orig_len || incl_len > MAX_PACKET.max(header.snaplen) || ts_frac >= fraction_limit
    }
}

impl<'a> Iterator for ClassicPackets<'a> {
    type Item = Result<Packet<'a>, RecordingError>;

    fn next(&mut self) -> Option<Self::Item> {
        let at = self.position;
        let item = self.step();
        if self.saw_end.get() {
            self.restart.get_or_insert(at);
        }
        item
    }
}

impl<'a> ClassicPackets<'a> {
    /// The next packet or damaged part (what [`Iterator::next`] returns).
    fn step(&mut self) -> Option<Result<Packet<'a>, RecordingError>> {
        let at = self.position;
        if at >= self.file.len() {
            self.saw_end.set(true);
            return None;
        }
        let (next, record) = match self.record_at(at) {
            Ok(found) => found,
            Err(kind) => {
                let resume = (at + 1..self.file.len()).find(|&candidate| self.resumable_at(candidate));
                if resume.is_none() {
                    // A longer window might hold the records to resume at.
                    self.saw_end.set(true);
                }
                self.position = resume.unwrap_or(self.file.len());
                return Some(Err(RecordingError {
                    offset: at,
                    kind,
                    resumed_at: resume,
                }));
            }
        };
        self.position = next;
        let nanos_per_fraction = match self.parser.header().ts_resolution {
            TsResolution::MicroSecond => 1_000,
            TsResolution::NanoSecond => 1,
        };
        let time = Duration::from_secs(record.ts_sec.into())
            + Duration::from_nanos(u64::from(record.ts_frac) * nanos_per_fraction);
        let data_offset = at + CLASSIC_RECORD_HEADER;
        Some(Ok(Packet {
            record: at,
            next,
            datalink: self.parser.header().datalink,
            data: &self.file[data_offset..next],
            data_offset,
            time: Some(time),
        }))
    }
}

#[derive(Clone, Copy, Debug)]
enum LinkLayer {
    Ethernet,
    LinuxCooked,
    Ip,
    /// BSD loopback: a 4-byte address family in the capturing host's byte order, then IP.
    Loopback,
}

fn link_layer(datalink: DataLink) -> Option<LinkLayer> {
    match datalink {
        DataLink::ETHERNET => Some(LinkLayer::Ethernet),
        DataLink::LINUX_SLL => Some(LinkLayer::LinuxCooked),
        DataLink::RAW | DataLink::IPV4 | DataLink::IPV6 => Some(LinkLayer::Ip),
        DataLink::NULL | DataLink::LOOP => Some(LinkLayer::Loopback),
        _ => None,
    }
}

/// The UDP payload of `packet`, or `None` for a packet that is not UDP.
fn udp_payload<'a>(packet: &Packet<'a>) -> Result<Option<Chunk<'a>>, ErrorKind> {
    let Some(link) = link_layer(packet.datalink) else {
        return Err(ErrorKind::UnsupportedLinkType(format!("{:?}", packet.datalink)));
    };
    let data = packet.data;
    let sliced = match link {
        LinkLayer::Ethernet => SlicedPacket::from_ethernet(data),
        LinkLayer::LinuxCooked => SlicedPacket::from_linux_sll(data),
        LinkLayer::Ip => SlicedPacket::from_ip(data),
        LinkLayer::Loopback => SlicedPacket::from_ip(data.get(4..).unwrap_or_default()),
    }
    .map_err(|error| ErrorKind::Packet(error.to_string()))?;
    if sliced.is_ip_payload_fragmented() {
        return Err(ErrorKind::IpFragment);
    }
    let Some(TransportSlice::Udp(udp)) = sliced.transport else {
        return Ok(None);
    };
    let payload = udp.payload();
    Ok(Some(Chunk {
        offset: packet.data_offset + offset_within(data, payload),
        time: packet.time.map(RecorderTime::SinceUnixEpoch),
        payload,
    }))
}

/// Where `part`, a sub-slice of `whole`, begins in it.
fn offset_within(whole: &[u8], part: &[u8]) -> usize {
    let offset = (part.as_ptr() as usize).wrapping_sub(whole.as_ptr() as usize);
    debug_assert!(offset + part.len() <= whole.len(), "not a sub-slice");
    offset
}
