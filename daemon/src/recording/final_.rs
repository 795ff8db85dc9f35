//! FINAL recorder files. Each record: `length: u16` (the whole record), error/board `u8`, line `u8`, day `u8`,
//! time of day `u24` in 10 ms, then one or more data blocks, then the trailer `A5 A5 A5 A5`.

use std::time::Duration;

use super::stream::{Frame, Framing};
use super::{be_uint, bytes_at, ErrorKind, RecorderTime};

const HEADER: usize = 8;
const TRAILER: [u8; 4] = [0xA5; 4];
/// Header, trailer and a data block of at least CAT, LEN and one FSPEC octet.
const MIN_RECORD: usize = HEADER + 4 + TRAILER.len();

#[derive(Clone, Copy, Debug)]
pub(super) struct FinalFraming;

impl Framing for FinalFraming {
    fn frame_at(&self, bytes: &[u8]) -> Result<Frame, ErrorKind> {
        let Some(header) = bytes_at::<HEADER>(bytes, 0) else {
            return Err(ErrorKind::Truncated {
                what: "FINAL header",
                needed: HEADER,
                available: bytes.len(),
            });
        };
        let len = usize::from(u16::from_be_bytes([header[0], header[1]]));
        if len < MIN_RECORD {
            return Err(ErrorKind::LengthTooShort {
                what: "FINAL record",
                length: len,
                minimum: MIN_RECORD,
            });
        }
        let Some(found) = bytes_at::<4>(bytes, len - TRAILER.len()) else {
            return Err(ErrorKind::Truncated {
                what: "FINAL record",
                needed: len,
                available: bytes.len(),
            });
        };
        if found != TRAILER {
            return Err(ErrorKind::FinalTrailer { found });
        }
        let centiseconds = be_uint([header[5], header[6], header[7]]);
        Ok(Frame {
            len,
            payload: HEADER..len - TRAILER.len(),
            time: Some(RecorderTime::OfDay(Duration::from_millis(centiseconds * 10))),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const RECORD: [u8; 16] = [
        0x00, 0x10, 0x00, 0x01, 0x0E, 0x00, 0x01, 0x00, 0x02, 0x00, 0x04, 0xF0, 0xA5, 0xA5, 0xA5, 0xA5,
    ];

    #[test]
    fn record_time_and_payload() {
        let frame = FinalFraming.frame_at(&RECORD).unwrap();
        assert_eq!((frame.len, frame.payload), (16, 8..12));
        assert_eq!(frame.time, Some(RecorderTime::OfDay(Duration::from_millis(2560))));
    }

    #[test]
    fn bad_trailer() {
        let mut record = RECORD;
        record[15] = 0;
        assert_eq!(
            FinalFraming.frame_at(&record),
            Err(ErrorKind::FinalTrailer {
                found: [0xA5, 0xA5, 0xA5, 0]
            })
        );
    }
}
