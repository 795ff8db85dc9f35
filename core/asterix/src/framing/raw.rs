//! ASTERIX data blocks back to back on a byte stream with no framing of its own.
//!
//! Nothing marks where a block starts, so after garbage (a line hit, a receiver started mid-block) the deframer
//! resynchronises: a position is taken as a block start only when its CAT is one decoded here, its LEN is
//! plausible, and every record of the block walks cleanly. Otherwise it moves on by one byte. Records carry so
//! little redundancy that the tail of a cut block and the head of the next can pass for a block, so after
//! garbage a block is also held until the header after it looks plausible too.

use super::{DeframerStats, Feed};
use crate::{cat001, cat002, cat021, cat034, cat048, Block, HEADER_LEN};

/// The smallest record: a one-octet FSPEC and a one-octet item.
const MIN_RECORD_LEN: usize = 2;

/// Turns arbitrary chunks of a raw ASTERIX stream into data blocks, with a buffer of `N` bytes (the longest
/// block it can deliver; 65 535 holds any).
///
/// A garbage position that looks like the header of a long block holds delivery back until LEN bytes have
/// arrived and failed to decode; checking is linear in the block length per garbage byte.
#[derive(Debug)]
pub struct RawDeframer<const N: usize> {
    buf: [u8; N],
    /// Bytes not yet delivered or skipped are `buf[start..end]`.
    start: usize,
    end: usize,
    /// Bytes were skipped since the last block delivered.
    resynchronising: bool,
    stats: DeframerStats,
}

impl<const N: usize> Default for RawDeframer<N> {
    fn default() -> Self {
        Self::new()
    }
}

impl<const N: usize> RawDeframer<N> {
    pub fn new() -> Self {
        RawDeframer {
            buf: [0; N],
            start: 0,
            end: 0,
            resynchronising: false,
            stats: DeframerStats::default(),
        }
    }

    pub fn stats(&self) -> DeframerStats {
        self.stats
    }

    /// Reads `input` up to the end of the next good block. See [`Feed`] for the calling loop.
    pub fn feed<'input>(&mut self, mut input: &'input [u8]) -> Feed<'input, '_> {
        loop {
            if let Some(block) = self.next_block() {
                return Feed::Frame {
                    payload: &self.buf[block],
                    remaining: input,
                };
            }
            if input.is_empty() {
                return Feed::Consumed;
            }
            self.buf.copy_within(self.start..self.end, 0);
            self.end -= self.start;
            self.start = 0;
            let taken = input.len().min(N - self.end);
            self.buf[self.end..self.end + taken].copy_from_slice(&input[..taken]);
            self.end += taken;
            input = &input[taken..];
        }
    }

    /// The range of the next good block in the buffer, skipping garbage before it; `None` when more bytes are
    /// needed to decide.
    fn next_block(&mut self) -> Option<core::ops::Range<usize>> {
        while self.end - self.start >= HEADER_LEN {
            let candidate = &self.buf[self.start..self.end];
            match plausible_len(candidate) {
                Some(len) if len > N => self.stats.overruns += 1,
                Some(len) if len > candidate.len() => return None,
                Some(len) if records_decode(&candidate[..len]) => {
                    // The next header confirms a block found after garbage (unless it could never fit).
                    let next_header = candidate.get(len..len + HEADER_LEN);
                    let confirmed = match next_header {
                        _ if !self.resynchronising || len + HEADER_LEN > N => true,
                        None => return None,
                        Some(next) => plausible_len(next).is_some(),
                    };
                    if confirmed {
                        self.stats.frames += 1;
                        self.resynchronising = false;
                        let block = self.start..self.start + len;
                        self.start += len;
                        return Some(block);
                    }
                }
                _ => {}
            }
            self.start += 1;
            self.stats.discarded_bytes += 1;
            self.resynchronising = true;
        }
        None
    }
}

/// LEN of the block header at the start of `bytes`, if its category is decoded here and LEN can hold a record.
fn plausible_len(bytes: &[u8]) -> Option<usize> {
    let len = usize::from(u16::from_be_bytes([*bytes.get(1)?, *bytes.get(2)?]));
    (is_decoded_category(bytes[0]) && len >= HEADER_LEN + MIN_RECORD_LEN).then_some(len)
}

fn is_decoded_category(category: u8) -> bool {
    matches!(
        category,
        cat001::CATEGORY | cat002::CATEGORY | cat021::CATEGORY | cat034::CATEGORY | cat048::CATEGORY
    )
}

fn records_decode(block: &[u8]) -> bool {
    Block::new_checked(block).is_ok_and(|block| block.records().all(|record| record.is_ok()))
}
