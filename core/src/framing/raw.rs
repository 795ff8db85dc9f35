//! ASTERIX data blocks back to back on a byte stream with no framing of its own.
//!
//! Nothing marks where a block starts, so after garbage (a line hit, a receiver started mid-block) the deframer
//! resynchronises: a position is taken as a block start only when its CAT is one decoded here, its LEN is
//! plausible, and every record of the block walks cleanly. Otherwise it moves on by one byte.

use super::{DeframerStats, Feed};
use crate::asterix::{cat001, cat002, cat034, cat048, Block, HEADER_LEN};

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
            let len = usize::from(u16::from_be_bytes([candidate[1], candidate[2]]));
            let plausible = is_decoded_category(candidate[0]) && len >= HEADER_LEN + MIN_RECORD_LEN;
            if plausible && len > N {
                self.stats.overruns += 1;
            } else if plausible && len > candidate.len() {
                return None;
            } else if plausible && records_decode(&candidate[..len]) {
                self.stats.frames += 1;
                let block = self.start..self.start + len;
                self.start += len;
                return Some(block);
            }
            self.start += 1;
            self.stats.discarded_bytes += 1;
        }
        None
    }
}

fn is_decoded_category(category: u8) -> bool {
    matches!(
        category,
        cat001::CATEGORY | cat002::CATEGORY | cat034::CATEGORY | cat048::CATEGORY
    )
}

fn records_decode(block: &[u8]) -> bool {
    Block::new_checked(block).is_ok_and(|block| block.records().all(|record| record.is_ok()))
}
