//! pcapng: the block walk, with its resynchronisation after a damaged block, and the interfaces' time stamps.

use std::cell::Cell;
use std::ops::Range;
use std::time::Duration;

use pcap_file::pcapng::blocks::interface_description::InterfaceDescriptionOption;
use pcap_file::pcapng::{Block, PcapNgParser};
use pcap_file::{Endianness, PcapError};

use super::super::{ErrorKind, RecordingError};
use super::Packet;

/// pcapng: blocks that carry their length at both ends; packets refer to interfaces described earlier.
pub(super) struct NextGenerationPackets<'a> {
    file: &'a [u8],
    position: usize,
    parser: PcapNgParser,
    /// The section header block and interface description blocks read so far in the current section: what the
    /// parser knows, which a window starting later must be given again.
    context: Vec<Range<usize>>,
    /// Set when a decision depended on where the bytes end (see [`crate::recording::Chunks::restart`]).
    saw_end: Cell<bool>,
    /// The position of the first step that saw the end.
    restart: Option<usize>,
}

impl std::fmt::Debug for NextGenerationPackets<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("NextGenerationPackets")
            .field("position", &self.position)
            .finish_non_exhaustive()
    }
}

/// Block type, block length; the packet blocks' fixed fields before the data.
const BLOCK_HEADER: usize = 8;
const ENHANCED_PACKET_FIELDS: usize = 20;
const SIMPLE_PACKET_FIELDS: usize = 4;
/// The obsolete Packet Block has the same fixed layout as the Enhanced Packet Block.
const OBSOLETE_PACKET_FIELDS: usize = 20;
/// Interface time stamps are in microseconds unless the interface says otherwise.
const DEFAULT_TIME_RESOLUTION: u8 = 6;

impl<'a> NextGenerationPackets<'a> {
    pub(super) fn new(file: &'a [u8], position: usize, parser: PcapNgParser) -> Self {
        NextGenerationPackets {
            file,
            position,
            parser,
            context: std::iter::once(0..position).collect(),
            saw_end: Cell::new(false),
            restart: None,
        }
    }

    pub(super) fn restart(&self) -> Option<usize> {
        self.restart
    }

    pub(super) fn context(&self) -> Vec<Range<usize>> {
        self.context.clone()
    }

    /// The length of a well-framed block at `at` (lengths at both ends agree), in the section's byte order.
    fn block_len_at(&self, at: usize) -> Option<usize> {
        let read_u32 = |offset: usize| -> Option<u32> {
            let Some(bytes) = self.file.get(offset..offset.checked_add(4)?) else {
                self.saw_end.set(true);
                return None;
            };
            let bytes: [u8; 4] = bytes.try_into().ok()?;
            Some(match self.parser.section().endianness {
                Endianness::Big => u32::from_be_bytes(bytes),
                Endianness::Little => u32::from_le_bytes(bytes),
            })
        };
        let len = usize::try_from(read_u32(at + 4)?).ok()?;
        (len >= 12 && len % 4 == 0 && read_u32(at.checked_add(len)? - 4)? as usize == len).then_some(len)
    }

    fn resumable_at(&self, at: usize) -> bool {
        match self.block_len_at(at) {
            Some(len) if at + len == self.file.len() => {
                self.saw_end.set(true);
                true
            }
            Some(len) => self.block_len_at(at + len).is_some(),
            None => false,
        }
    }

    /// Time stamp `ticks` of interface `interface` as a duration since the epoch (the interface's `if_tsresol`
    /// option: 10^-n s, or 2^-n s when the top bit is set). `None` for an interface the capture never described.
    fn capture_time(&self, interface: u32, ticks: u64) -> Option<Duration> {
        let description = self.parser.interfaces().get(usize::try_from(interface).ok()?)?;
        let resolution = description
            .options
            .iter()
            .find_map(|option| match option {
                InterfaceDescriptionOption::IfTsResol(resolution) => Some(*resolution),
                _ => None,
            })
            .unwrap_or(DEFAULT_TIME_RESOLUTION);
        let exponent = u32::from(resolution & 0x7F);
        let ticks_per_second: u128 = if resolution & 0x80 == 0 {
            10u128.checked_pow(exponent)?
        } else {
            1u128.checked_shl(exponent)?
        };
        let nanos = u128::from(ticks) * 1_000_000_000 / ticks_per_second;
        Some(Duration::from_nanos(u64::try_from(nanos).ok()?))
    }
}

impl<'a> Iterator for NextGenerationPackets<'a> {
    type Item = Result<Packet<'a>, RecordingError>;

    fn next(&mut self) -> Option<Self::Item> {
        loop {
            let at = self.position;
            let item = self.step();
            if self.saw_end.get() {
                // Blocks skipped before this one were read whole: the restart is at this block.
                self.restart.get_or_insert(at);
            }
            match item {
                Step::Skipped => continue,
                Step::Done => return None,
                Step::Item(item) => return Some(item),
            }
        }
    }
}

/// One block's worth of [`NextGenerationPackets`].
enum Step<'a> {
    Item(Result<Packet<'a>, RecordingError>),
    /// A block that holds no packet (section header, interface description, statistics, ...).
    Skipped,
    Done,
}

impl<'a> NextGenerationPackets<'a> {
    fn step(&mut self) -> Step<'a> {
        let at = self.position;
        if at >= self.file.len() {
            self.saw_end.set(true);
            return Step::Done;
        }
        let (next, packet) = match self.parser.next_block(&self.file[at..]) {
            Ok((rest, block)) => {
                let next = self.file.len() - rest.len();
                match block {
                    Block::SectionHeader(_) => self.context = std::iter::once(at..next).collect(),
                    Block::InterfaceDescription(_) => self.context.push(at..next),
                    _ => {}
                }
                (next, packet_of(&block))
            }
            Err(error) => {
                if matches!(error, PcapError::IncompleteBuffer) && self.block_len_at(at).is_none() {
                    // The block may run on past the bytes (a block whose frame holds but whose body is
                    // short of its own fields is damage wherever the bytes end).
                    self.saw_end.set(true);
                }
                // A block whose frame holds is skipped alone; otherwise look for the next well-framed block
                // (blocks are 32-bit aligned).
                let resume = match self.block_len_at(at) {
                    Some(len) => Some(at + len),
                    None => (at + 4..self.file.len())
                        .step_by(4)
                        .find(|&candidate| self.resumable_at(candidate)),
                };
                if resume.is_none() {
                    // A longer window might hold the blocks to resume at.
                    self.saw_end.set(true);
                }
                self.position = resume.unwrap_or(self.file.len());
                let kind = ErrorKind::Capture(format!("pcapng block: {error}"));
                return Step::Item(Err(RecordingError {
                    offset: at,
                    kind,
                    resumed_at: resume,
                }));
            }
        };
        self.position = next;
        let Some(packet) = packet else {
            return Step::Skipped;
        };
        let Some(description) = self.parser.interfaces().get(packet.interface as usize) else {
            let kind = ErrorKind::Capture(format!("pcapng packet of undescribed interface {}", packet.interface));
            return Step::Item(Err(RecordingError {
                offset: at,
                kind,
                resumed_at: Some(next),
            }));
        };
        let datalink = description.linktype;
        let time = packet
            .ticks
            .and_then(|ticks| self.capture_time(packet.interface, ticks));
        let data_offset = at + BLOCK_HEADER + packet.fields;
        let data = &self.file[data_offset..data_offset + packet.captured];
        Step::Item(Ok(Packet {
            record: at,
            next,
            datalink,
            data,
            data_offset,
            time,
        }))
    }
}

/// Where a pcapng packet block keeps its packet.
struct PacketBlock {
    interface: u32,
    /// Time stamp in the interface's units; simple packet blocks have none.
    ticks: Option<u64>,
    /// Bytes of fixed fields between the block header and the packet data.
    fields: usize,
    captured: usize,
}

fn packet_of(block: &Block<'_>) -> Option<PacketBlock> {
    match block {
        // pcap-file 2.0 stores the raw 64-bit time stamp as if it were nanoseconds: it is ticks of the interface.
        Block::EnhancedPacket(packet) => Some(PacketBlock {
            interface: packet.interface_id,
            ticks: u64::try_from(packet.timestamp.as_nanos()).ok(),
            fields: ENHANCED_PACKET_FIELDS,
            captured: packet.data.len(),
        }),
        Block::SimplePacket(packet) => Some(PacketBlock {
            interface: 0,
            ticks: None,
            fields: SIMPLE_PACKET_FIELDS,
            captured: packet.data.len(),
        }),
        Block::Packet(packet) => Some(PacketBlock {
            interface: packet.interface_id.into(),
            ticks: Some(packet.timestamp),
            fields: OBSOLETE_PACKET_FIELDS,
            captured: packet.data.len(),
        }),
        _ => None,
    }
}
