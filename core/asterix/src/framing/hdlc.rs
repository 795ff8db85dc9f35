//! Asynchronous HDLC carrying ASTERIX: `7E | address 01 | control 03 | data blocks | FCS (2, low byte first) | 7E`,
//! with 0x7E and 0x7D inside the frame sent as 0x7D followed by the byte XOR 0x20 (RFC 1662 byte stuffing).

use super::crc::{register_of, CRC16_X25_RESIDUE};
use super::{DeframerStats, Error, Feed};

pub const FLAG: u8 = 0x7e;
pub const ESCAPE: u8 = 0x7d;
/// XORed into an escaped byte.
pub const ESCAPE_XOR: u8 = 0x20;
/// The address of ASTERIX radar links (all stations).
pub const ADDRESS: u8 = 0x01;
/// Unnumbered information.
pub const CONTROL: u8 = 0x03;

const HEADER_LEN: usize = 2;
const FCS_LEN: usize = 2;

/// Bytes an encoded frame of `payload_len` bytes takes at most (every byte escaped).
pub const fn max_encoded_len(payload_len: usize) -> usize {
    2 + 2 * (HEADER_LEN + payload_len + FCS_LEN)
}

/// Writes one frame (flags included) carrying `payload` into `out`; returns its length. Only 0x7E and 0x7D are
/// escaped: radar links do not negotiate an async control character map.
pub fn encode_frame(payload: &[u8], out: &mut [u8]) -> Result<usize, Error> {
    let header = [ADDRESS, CONTROL];
    let fcs = !super::crc::update(register_of(&header), payload);
    let fcs_bytes = fcs.to_le_bytes();
    let body = || header.iter().chain(payload).chain(&fcs_bytes).copied();
    let needed = 2 + body().map(|byte| if needs_escape(byte) { 2 } else { 1 }).sum::<usize>();
    if needed > out.len() {
        return Err(Error::BufferTooSmall {
            needed,
            available: out.len(),
        });
    }
    out[0] = FLAG;
    let mut len = 1;
    for byte in body() {
        if needs_escape(byte) {
            out[len] = ESCAPE;
            out[len + 1] = byte ^ ESCAPE_XOR;
            len += 2;
        } else {
            out[len] = byte;
            len += 1;
        }
    }
    out[len] = FLAG;
    Ok(len + 1)
}

fn needs_escape(byte: u8) -> bool {
    byte == FLAG || byte == ESCAPE
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum State {
    /// No flag seen yet: where a frame starts is unknown.
    Hunting,
    InFrame,
    /// The frame overran the buffer or was aborted; wait for the next flag.
    Discarding,
}

/// Turns arbitrary chunks of an asynchronous HDLC line into frame payloads (ASTERIX data blocks), with a frame
/// buffer of `N` bytes (address, control, data and FCS, unescaped).
#[derive(Debug)]
pub struct HdlcDeframer<const N: usize> {
    buf: [u8; N],
    len: usize,
    escaped: bool,
    state: State,
    stats: DeframerStats,
}

impl<const N: usize> Default for HdlcDeframer<N> {
    fn default() -> Self {
        Self::new()
    }
}

impl<const N: usize> HdlcDeframer<N> {
    pub fn new() -> Self {
        HdlcDeframer {
            buf: [0; N],
            len: 0,
            escaped: false,
            state: State::Hunting,
            stats: DeframerStats::default(),
        }
    }

    pub fn stats(&self) -> DeframerStats {
        self.stats
    }

    /// Reads `input` up to the end of the next good frame. See [`Feed`] for the calling loop.
    pub fn feed<'input>(&mut self, input: &'input [u8]) -> Feed<'input, '_> {
        for (index, &byte) in input.iter().enumerate() {
            if byte == FLAG {
                let ended = self.state == State::InFrame && !self.escaped;
                if self.state == State::InFrame && self.escaped {
                    self.stats.malformed += 1;
                }
                let frame_len = core::mem::take(&mut self.len);
                self.state = State::InFrame;
                self.escaped = false;
                if ended && frame_len > 0 && self.frame_is_good(frame_len) {
                    self.stats.frames += 1;
                    let payload = &self.buf[HEADER_LEN..frame_len - FCS_LEN];
                    return Feed::Frame {
                        payload,
                        remaining: &input[index + 1..],
                    };
                }
                continue;
            }
            match self.state {
                State::Hunting => self.stats.discarded_bytes += 1,
                State::Discarding => {}
                State::InFrame if byte == ESCAPE && !self.escaped => self.escaped = true,
                State::InFrame => {
                    let unescaped = if self.escaped { byte ^ ESCAPE_XOR } else { byte };
                    self.escaped = false;
                    if self.len == N {
                        self.stats.overruns += 1;
                        self.state = State::Discarding;
                    } else {
                        self.buf[self.len] = unescaped;
                        self.len += 1;
                    }
                }
            }
        }
        Feed::Consumed
    }

    /// Counts what is wrong with the frame in `buf[..len]`, if anything.
    fn frame_is_good(&mut self, len: usize) -> bool {
        let frame = &self.buf[..len];
        // An empty information field carries no data block: as useless as a frame cut short.
        if len <= HEADER_LEN + FCS_LEN {
            self.stats.malformed += 1;
            return false;
        }
        if register_of(frame) != CRC16_X25_RESIDUE {
            self.stats.fcs_errors += 1;
            return false;
        }
        if frame[0] != ADDRESS || frame[1] != CONTROL {
            self.stats.malformed += 1;
            return false;
        }
        true
    }
}
