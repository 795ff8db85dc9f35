//! GPS recorder files: a 2200-byte file header, then each data block followed by a 10-byte trailer whose bytes
//! 6, 7 and 8 hold the time of day as a `u24` in 1/128 s (the sample parsegps.gps: first block stamped 279/128 s).

use std::time::Duration;

use azbias_core::asterix::item::TIME_TICKS_PER_SECOND;

use super::stream::{block_len, Frame, FramedStream, Framing};
use super::{be_uint, Chunk, ErrorKind, RecorderTime, RecordingError};

/// The file header; its content (0xCD filler in the sample) is not needed.
const FILE_HEADER: usize = 2200;
const TRAILER: usize = 10;

#[derive(Clone, Copy, Debug)]
pub(super) struct GpsFraming;

impl Framing for GpsFraming {
    fn frame_at(&self, bytes: &[u8]) -> Result<Frame, ErrorKind> {
        let block = block_len(bytes)?;
        let Some(trailer) = bytes.get(block..block + TRAILER) else {
            return Err(ErrorKind::Truncated {
                what: "GPS trailer",
                needed: TRAILER,
                available: bytes.len() - block,
            });
        };
        let ticks = be_uint([trailer[6], trailer[7], trailer[8]]);
        Ok(Frame {
            len: block + TRAILER,
            payload: 0..block,
            time: Some(RecorderTime::OfDay(Duration::from_nanos(
                ticks * 1_000_000_000 / u64::from(TIME_TICKS_PER_SECOND),
            ))),
        })
    }
}

/// The file header, then a [`FramedStream`] of blocks with trailers.
#[derive(Debug)]
pub(super) struct GpsReader<'a> {
    short_header: Option<usize>,
    /// The bytes end inside the file header: a longer window must start again at the file's beginning.
    header_cut_short: bool,
    frames: FramedStream<'a, GpsFraming>,
}

impl<'a> GpsReader<'a> {
    pub fn new(bytes: &'a [u8]) -> Self {
        GpsReader {
            short_header: (bytes.len() < FILE_HEADER).then_some(bytes.len()),
            header_cut_short: bytes.len() < FILE_HEADER,
            frames: FramedStream::new(bytes, GpsFraming).starting_at(FILE_HEADER.min(bytes.len())),
        }
    }

    /// Where a longer window must start again (see [`super::Chunks::restart`]).
    pub fn restart(&self) -> Option<usize> {
        if self.header_cut_short {
            Some(0)
        } else {
            self.frames.restart()
        }
    }

    /// The file header, which a window starting later must be given again.
    pub fn context(&self) -> Vec<std::ops::Range<usize>> {
        std::iter::once(0..FILE_HEADER).collect()
    }
}

impl<'a> Iterator for GpsReader<'a> {
    type Item = Result<Chunk<'a>, RecordingError>;

    fn next(&mut self) -> Option<Self::Item> {
        if let Some(available) = self.short_header.take() {
            let kind = ErrorKind::Truncated {
                what: "GPS file header",
                needed: FILE_HEADER,
                available,
            };
            return Some(Err(RecordingError {
                offset: 0,
                kind,
                resumed_at: None,
            }));
        }
        self.frames.next()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn block_and_trailer_time() {
        let bytes = [
            0x02, 0x00, 0x04, 0xF0, 0x11, 0xD2, 0x8F, 0x0A, 0x00, 0x00, 0x00, 0x01, 0x17, 0x00,
        ];
        let frame = GpsFraming.frame_at(&bytes).unwrap();
        assert_eq!((frame.len, frame.payload), (14, 0..4));
        assert_eq!(
            frame.time,
            Some(RecorderTime::OfDay(Duration::from_secs_f64(279.0 / 128.0)))
        );
    }
}
