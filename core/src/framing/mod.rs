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
