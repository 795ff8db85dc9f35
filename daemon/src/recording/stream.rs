//! Streams of self-delimiting frames (raw blocks, ORADIS, FINAL, GPS) and how to resume after damage.

use std::cell::Cell;
use std::ops::Range;

use super::{Chunk, ErrorKind, RecorderTime, RecordingError};

/// One well-formed frame at the start of a byte slice.
#[derive(Clone, Debug, PartialEq, Eq)]
pub(super) struct Frame {
    /// The whole frame, header and trailer included.
    pub len: usize,
    /// Where the ASTERIX payload lies inside the frame.
    pub payload: Range<usize>,
    pub time: Option<RecorderTime>,
}

/// A recording format whose frames each say how long they are.
pub(super) trait Framing {
    /// The frame at the start of `bytes`, checked as far as the format allows.
    fn frame_at(&self, bytes: &[u8]) -> Result<Frame, ErrorKind>;
}

/// How many frames at the start of a file must be well formed for [`FramedStream::starts_well`].
const FRAMES_TO_RECOGNISE: usize = 3;

/// Reads consecutive frames from a slice that lies at `base` in the file.
#[derive(Debug)]
pub(super) struct FramedStream<'a, F> {
    bytes: &'a [u8],
    base: usize,
    position: usize,
    framing: F,
    /// Set when a decision depended on where the bytes end (a frame cut short by it, a frame ending exactly at
    /// it): over a window of a longer file, the decision may differ from the whole file's.
    saw_end: Cell<bool>,
    /// The position of the first step that [`FramedStream::saw_end`], where a longer window must start again.
    restart: Option<usize>,
}

impl<'a, F: Framing> FramedStream<'a, F> {
    pub fn new(bytes: &'a [u8], framing: F) -> Self {
        Self::within(bytes, 0, framing)
    }

    /// A stream over `bytes`, a part of the file starting at file offset `base` (a UDP payload, say).
    pub fn within(bytes: &'a [u8], base: usize, framing: F) -> Self {
        FramedStream {
            bytes,
            base,
            position: 0,
            framing,
            saw_end: Cell::new(false),
            restart: None,
        }
    }

    /// Skips a file header that carries no frames.
    pub fn starting_at(mut self, position: usize) -> Self {
        self.position = position;
        self
    }

    /// Whether the first few frames (all of them, in a short stream) are well formed and end together with the
    /// bytes or at another frame.
    pub fn starts_well(&self) -> bool {
        let mut at = self.position;
        for _ in 0..FRAMES_TO_RECOGNISE {
            if at == self.bytes.len() {
                return at > self.position;
            }
            match self.framing.frame_at(&self.bytes[at..]) {
                Ok(frame) => at += frame.len,
                Err(_) => return false,
            }
        }
        true
    }

    /// Whether a frame starts at `at` that ends the bytes or is followed by another well-formed frame.
    fn resumable_at(&self, at: usize) -> bool {
        let Ok(frame) = self.frame_at(at) else {
            return false;
        };
        let next = at + frame.len;
        if next == self.bytes.len() {
            self.saw_end.set(true);
            return true;
        }
        self.frame_at(next).is_ok()
    }

    /// The frame at `at`, noting whether the bytes' end cut it short.
    fn frame_at(&self, at: usize) -> Result<Frame, ErrorKind> {
        let frame = self.framing.frame_at(&self.bytes[at..]);
        if matches!(frame, Err(ErrorKind::Truncated { .. })) {
            self.saw_end.set(true);
        }
        frame
    }

    /// Where reading must start again in a longer window, if a step so far depended on where the bytes end.
    pub fn restart(&self) -> Option<usize> {
        self.restart
    }
}

impl<'a, F: Framing> Iterator for FramedStream<'a, F> {
    type Item = Result<Chunk<'a>, RecordingError>;

    fn next(&mut self) -> Option<Self::Item> {
        let start = self.position;
        let item = self.step();
        if self.saw_end.get() {
            self.restart.get_or_insert(start);
        }
        item
    }
}

impl<'a, F: Framing> FramedStream<'a, F> {
    /// The next frame or damaged part (what [`Iterator::next`] returns).
    fn step(&mut self) -> Option<Result<Chunk<'a>, RecordingError>> {
        let start = self.position;
        let Some(rest) = self.bytes.get(start..).filter(|rest| !rest.is_empty()) else {
            self.saw_end.set(true);
            return None;
        };
        match self.frame_at(start) {
            Ok(frame) => {
                self.position += frame.len;
                let payload = &rest[frame.payload.clone()];
                Some(Ok(Chunk {
                    offset: self.base + start + frame.payload.start,
                    time: frame.time,
                    payload,
                }))
            }
            Err(kind) => {
                let resume = (start + 1..self.bytes.len()).find(|&at| self.resumable_at(at));
                if resume.is_none() {
                    // A longer window might hold the frames to resume at.
                    self.saw_end.set(true);
                }
                self.position = resume.unwrap_or(self.bytes.len());
                Some(Err(RecordingError {
                    offset: self.base + start,
                    kind,
                    resumed_at: resume.map(|at| self.base + at),
                }))
            }
        }
    }
}

/// The ASTERIX data block length (the block's own `LEN` field) at the start of `bytes`, checked to fit.
pub(super) fn block_len(bytes: &[u8]) -> Result<usize, ErrorKind> {
    /// CAT, LEN and at least one FSPEC octet.
    const MIN_BLOCK: usize = 4;
    let Some([_cat, high, low]) = super::bytes_at::<3>(bytes, 0) else {
        return Err(ErrorKind::Truncated {
            what: "data block header",
            needed: 3,
            available: bytes.len(),
        });
    };
    let len = usize::from(u16::from_be_bytes([high, low]));
    if len < MIN_BLOCK {
        return Err(ErrorKind::LengthTooShort {
            what: "data block",
            length: len,
            minimum: MIN_BLOCK,
        });
    }
    if len > bytes.len() {
        return Err(ErrorKind::Truncated {
            what: "data block",
            needed: len,
            available: bytes.len(),
        });
    }
    Ok(len)
}

#[cfg(test)]
mod tests {
    use super::super::raw::RawFraming;
    use super::*;

    #[test]
    fn resumes_after_garbage_and_reports_file_offsets() {
        // Two good blocks with 3 garbage bytes (an impossible LEN of 0) between them.
        let bytes = [0x30, 0x00, 0x05, 0x80, 0x01, 0xFF, 0x00, 0x00, 0x22, 0x00, 0x04, 0x80];
        let items: Vec<_> = FramedStream::within(&bytes, 100, RawFraming).collect();
        assert_eq!(items.len(), 3);
        assert_eq!(items[0].as_ref().unwrap().offset, 100);
        let error = items[1].as_ref().unwrap_err();
        assert_eq!((error.offset, error.resumed_at), (105, Some(108)));
        assert_eq!(items[2].as_ref().unwrap().payload, &bytes[8..]);
    }

    #[test]
    fn truncated_tail_is_one_error() {
        let bytes = [0x30, 0x00, 0x05, 0x80, 0x01, 0x30, 0x00, 0x09, 0x80];
        let items: Vec<_> = FramedStream::new(&bytes, RawFraming).collect();
        assert_eq!(items.len(), 2);
        let error = items[1].as_ref().unwrap_err();
        assert_eq!(error.offset, 5);
        assert!(matches!(
            error.kind,
            ErrorKind::Truncated {
                needed: 9,
                available: 4,
                ..
            }
        ));
        assert_eq!(error.resumed_at, None);
    }
}
