//! Raw recordings (`.ast`, `.raw`): ASTERIX data blocks back to back, nothing else.

use super::stream::{block_len, Frame, Framing};
use super::ErrorKind;

/// Each frame is one data block, delimited by its own `LEN`.
#[derive(Clone, Copy, Debug)]
pub(super) struct RawFraming;

impl Framing for RawFraming {
    fn frame_at(&self, bytes: &[u8]) -> Result<Frame, ErrorKind> {
        let len = block_len(bytes)?;
        Ok(Frame {
            len,
            payload: 0..len,
            time: None,
        })
    }
}
