//! Serial framings that carry ASTERIX data blocks.
//!
//! Both deframers have the shape of postcard's `CobsAccumulator::feed`: the caller hands over whatever chunk a
//! serial read returned, and gets back either [`Feed::Consumed`] (the chunk is used up, no frame finished) or
//! [`Feed::Frame`] with the frame's payload and the unread rest of the chunk, to be fed again. The capacity of the
//! frame buffer is a const generic; errors on the line (bad FCS, overrun, garbage) are counted in
//! [`DeframerStats`] and never stop the deframer.
//!
//! - [`hdlc::HdlcDeframer`]`<N>`: asynchronous HDLC (0x7E flags, 0x7D escapes), address 0x01, control 0x03,
//!   CRC-16/X.25 FCS; the payload is one or more ASTERIX data blocks. [`hdlc::encode_frame`] writes a frame.
//! - [`raw::RawDeframer`]`<N>`: data blocks back to back with no framing; resynchronises after garbage by
//!   requiring a plausible CAT and LEN and records that decode. Each frame is exactly one data block.
//! - [`crc16_x25`]: the FCS.

mod crc;
pub mod hdlc;
pub mod raw;

pub use crc::{crc16_x25, CRC16_X25_RESIDUE};

use core::fmt;

/// What one call of a deframer's `feed` produced.
///
/// Call `feed` again with `remaining` (even when it is empty: a frame may already be buffered) until it
/// returns `Consumed`:
/// ```
/// # use azbias_asterix::framing::{hdlc::HdlcDeframer, Feed};
/// # let mut deframer = HdlcDeframer::<512>::new();
/// # let chunk: &[u8] = &[];
/// let mut window = chunk;
/// while let Feed::Frame { payload, remaining } = deframer.feed(window) {
///     // payload: ASTERIX data blocks
///     window = remaining;
/// }
/// ```
#[derive(Debug, PartialEq, Eq)]
pub enum Feed<'input, 'frame> {
    /// All input is used up and no frame is complete.
    Consumed,
    /// A frame is complete; `remaining` is the input not yet read.
    Frame {
        payload: &'frame [u8],
        remaining: &'input [u8],
    },
}

/// Counters of what a deframer saw on the line, since it was made.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct DeframerStats {
    /// Frames delivered.
    pub frames: u64,
    /// HDLC frames dropped for a bad FCS.
    pub fcs_errors: u64,
    /// Frames dropped because they did not fit the buffer.
    pub overruns: u64,
    /// HDLC frames dropped for their shape: too short, aborted (0x7D 0x7E), unexpected address or control.
    pub malformed: u64,
    /// Bytes skipped outside frames: before the first HDLC flag, or raw-stream garbage while resynchronising.
    pub discarded_bytes: u64,
}

/// Why a frame could not be written.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[non_exhaustive]
pub enum Error {
    BufferTooSmall { needed: usize, available: usize },
}

impl fmt::Display for Error {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match *self {
            Error::BufferTooSmall { needed, available } => {
                write!(
                    f,
                    "frame buffer too small: {needed} bytes needed, {available} available"
                )
            }
        }
    }
}

impl core::error::Error for Error {}
