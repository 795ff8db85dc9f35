//! ORADIS framing: `count: u16` (the whole frame, this 6-byte header included), `time: u32`, then the data block.
//!
//! The time is read as milliseconds since midnight: in the sample capture cat_001_002.pcap the first frame says
//! 45 826 101 and the CAT002 sector message a few frames later carries a time of day of 45 826.18 s.

use std::time::Duration;

use super::stream::{block_len, Frame, Framing};
use super::{be_uint, bytes_at, ErrorKind, RecorderTime};

const HEADER: usize = 6;

#[derive(Clone, Copy, Debug)]
pub(super) struct OradisFraming;

impl Framing for OradisFraming {
    fn frame_at(&self, bytes: &[u8]) -> Result<Frame, ErrorKind> {
        let Some(header) = bytes_at::<HEADER>(bytes, 0) else {
            return Err(ErrorKind::Truncated {
                what: "ORADIS header",
                needed: HEADER,
                available: bytes.len(),
            });
        };
        let count = usize::from(u16::from_be_bytes([header[0], header[1]]));
        if count > bytes.len() {
            return Err(ErrorKind::Truncated {
                what: "ORADIS frame",
                needed: count,
                available: bytes.len(),
            });
        }
        if count < HEADER {
            return Err(ErrorKind::LengthTooShort {
                what: "ORADIS frame",
                length: count,
                minimum: HEADER,
            });
        }
        let carried = &bytes[HEADER..count];
        // The first block must fit the count; blocks after it, if any, are the codec's to check.
        block_len(carried).map_err(|_| ErrorKind::OradisCount {
            count,
            block_len: leading_block_len(carried),
        })?;
        let millis = be_uint([header[2], header[3], header[4], header[5]]);
        Ok(Frame {
            len: count,
            payload: HEADER..count,
            time: Some(RecorderTime::OfDay(Duration::from_millis(millis))),
        })
    }
}

/// The `LEN` the carried bytes claim for their first block (0 when not even that is there), for the message.
fn leading_block_len(carried: &[u8]) -> usize {
    bytes_at::<2>(carried, 1).map_or(0, |len| usize::from(u16::from_be_bytes(len)))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn frame_time_and_payload() {
        let bytes = [0x00, 0x0A, 0x02, 0xBB, 0x40, 0x35, 0x02, 0x00, 0x04, 0xF0];
        let frame = OradisFraming.frame_at(&bytes).unwrap();
        assert_eq!(frame.len, 10);
        assert_eq!(frame.payload, 6..10);
        assert_eq!(frame.time, Some(RecorderTime::OfDay(Duration::from_millis(45_826_101))));
    }

    #[test]
    fn count_too_small_for_block() {
        let bytes = [0x00, 0x09, 0, 0, 0, 0, 0x02, 0x00, 0x04, 0xF0];
        assert_eq!(
            OradisFraming.frame_at(&bytes),
            Err(ErrorKind::OradisCount { count: 9, block_len: 4 })
        );
    }
}
