//! The decode walk: recording -> data blocks -> checked records, with the CAT002 time reference CAT001 needs.
//!
//! [`PayloadWalk`] walks one payload (a datagram, a deframed frame, a recording chunk) and is the one walk the
//! station ([`crate::station`]) and `azbias decode` ([`crate::cli::decode`]) share; [`decode_recording`] walks a
//! whole recording with it. Codec errors are counted by `asterix::Error::name()`, their one stable name.

use std::collections::HashMap;
use std::fmt;
use std::io::{self, Read};

use azbias_core::asterix::item::SECONDS_PER_DAY;
use azbias_core::asterix::{self, DataSource, Record, TimeOfDay};

use crate::recording::{self, Chunk, Format, RecorderTime, RecordingError};

/// What [`decode_recording`] finds, in file order.
#[derive(Debug)]
pub enum Decoded<'a> {
    Record(DecodedRecord<'a>),
    /// A data block of a category azbias does not decode (CAT008, CAT062, ...): skipped, to be counted.
    Skipped {
        offset: usize,
        category: u8,
    },
    Error(DecodeError),
}

/// One checked record and where it came from.
#[derive(Debug)]
pub struct DecodedRecord<'a> {
    /// File offset of the record's first byte (its FSPEC).
    pub offset: usize,
    pub record: Record<'a>,
    /// The recorder's (or capture's) time stamp of the payload holding the record.
    pub recorded: Option<RecorderTime>,
    /// For CAT001, whose I001/141 holds only the low 16 bits of the time: the full time of day it is resolved
    /// against (the last CAT002 time of day of the same radar, else the recording's clock).
    pub time_reference: Option<TimeOfDay>,
}

/// A part of a recording that could not be decoded.
#[derive(Debug)]
pub struct DecodeError {
    /// File offset of the damaged structure.
    pub offset: usize,
    /// Short stable name, for counting (`--stats`).
    pub kind: String,
    pub message: String,
}

impl fmt::Display for DecodeError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        // Recording errors carry their offset in the message already.
        if self.message.starts_with("byte ") {
            f.write_str(&self.message)
        } else {
            write!(f, "byte {}: {}", self.offset, self.message)
        }
    }
}

/// Decodes a whole recording, handing every record and every error to `sink` in file order. A bad block header
/// loses the rest of its payload (block LEN is the only way to the next block); a bad record loses the rest of
/// its block (records carry no length); the recording reader resumes after damaged frames.
pub fn decode_recording<'a>(bytes: &'a [u8], format: Format, mut sink: impl FnMut(Decoded<'a>)) {
    let mut walk = PayloadWalk::default();
    for chunk in recording::read(bytes, format) {
        decode_chunk(&mut walk, chunk, &mut sink);
    }
}

/// [`decode_recording`] over a file, read in windows ([`recording::read_file`]) so that memory does not grow with
/// the file. Returns the file's length.
pub fn decode_file(file: impl Read, format: Format, mut sink: impl FnMut(Decoded<'_>)) -> io::Result<u64> {
    let mut walk = PayloadWalk::default();
    recording::read_file(file, format, recording::WINDOW, |chunk| {
        decode_chunk(&mut walk, chunk, &mut sink)
    })
}

/// One payload (or damaged part) of a recording through `walk` into `sink`.
fn decode_chunk<'a>(
    walk: &mut PayloadWalk,
    chunk: Result<Chunk<'a>, RecordingError>,
    sink: &mut impl FnMut(Decoded<'a>),
) {
    let chunk = match chunk {
        Ok(chunk) => chunk,
        Err(error) => {
            sink(Decoded::Error(DecodeError {
                offset: error.offset,
                kind: error.kind.name().to_owned(),
                message: error.to_string(),
            }));
            return;
        }
    };
    walk.payload(chunk.payload, chunk.offset, |walked| match walked {
        Walked::Block => {}
        Walked::SkippedBlock { offset, category } => sink(Decoded::Skipped { offset, category }),
        Walked::Record {
            offset,
            record,
            cat002_time,
        } => {
            let time_reference = match record {
                Record::Cat001(_) => cat002_time.or_else(|| chunk.time.and_then(clock_time_of_day)),
                _ => None,
            };
            sink(Decoded::Record(DecodedRecord {
                offset,
                record,
                recorded: chunk.time,
                time_reference,
            }));
        }
        Walked::BlockError { offset, error } => sink(Decoded::Error(codec_error(offset, "data block", &error))),
        Walked::RecordError {
            offset,
            category,
            error,
        } => sink(Decoded::Error(codec_error(
            offset,
            &format!("CAT{category:03} record"),
            &error,
        ))),
    });
}

/// What [`PayloadWalk::payload`] finds, in byte order.
#[derive(Debug)]
pub enum Walked<'a> {
    /// A data block whose header is sound (its records follow).
    Block,
    /// A sound data block of a category azbias does not decode, skipped whole (its header gives its length).
    SkippedBlock { offset: usize, category: u8 },
    Record {
        /// Offset of the record's first byte (its FSPEC), counted from the payload's `offset`.
        offset: usize,
        record: Record<'a>,
        /// For CAT001, whose I001/141 holds only the low 16 bits of the time: the last CAT002 time of day of the
        /// same radar, if one came (the caller falls back on its own clock).
        cat002_time: Option<TimeOfDay>,
    },
    /// A bad block header: the rest of the payload is lost (block LEN is the only way to the next block).
    BlockError { offset: usize, error: asterix::Error },
    /// A bad record: the rest of its block is lost (records carry no length).
    RecordError {
        offset: usize,
        category: u8,
        error: asterix::Error,
    },
}

/// Walks payloads into blocks and checked records, remembering each radar's last CAT002 time of day across
/// payloads. Memory is bounded by the 65 536 possible SAC/SIC pairs.
#[derive(Debug, Default)]
pub struct PayloadWalk {
    last_cat002_time: HashMap<DataSource, TimeOfDay>,
}

impl PayloadWalk {
    /// Walks one payload (one or more data blocks) whose first byte is at `offset`, handing what it finds to `sink`.
    pub fn payload<'a>(&mut self, payload: &'a [u8], offset: usize, mut sink: impl FnMut(Walked<'a>)) {
        let mut block_offset = offset;
        for block in asterix::blocks(payload) {
            let block = match block {
                Ok(block) => block,
                Err(error) => {
                    return sink(Walked::BlockError {
                        offset: block_offset,
                        error,
                    })
                }
            };
            let category = block.category();
            if !asterix::is_decoded_category(category) {
                sink(Walked::SkippedBlock {
                    offset: block_offset,
                    category,
                });
                block_offset += block.into_inner().len();
                continue;
            }
            sink(Walked::Block);
            // `Block::records` borrows the view; walking the block's own bytes keeps the records' lifetime `'a`.
            let block_bytes: &'a [u8] = block.into_inner();
            let mut rest = &block_bytes[asterix::HEADER_LEN..];
            let mut record_offset = block_offset + asterix::HEADER_LEN;
            while !rest.is_empty() {
                let record = match Record::new_checked(category, rest) {
                    Ok(record) => record,
                    Err(error) => {
                        sink(Walked::RecordError {
                            offset: record_offset,
                            category,
                            error,
                        });
                        break;
                    }
                };
                let cat002_time = match &record {
                    Record::Cat002(record) => {
                        if let (Some(source), Some(time)) = (record.data_source(), record.time_of_day()) {
                            self.last_cat002_time.insert(source, time);
                        }
                        None
                    }
                    Record::Cat001(record) => record
                        .data_source()
                        .and_then(|source| self.last_cat002_time.get(&source).copied()),
                    _ => None,
                };
                let length = record.raw().len();
                sink(Walked::Record {
                    offset: record_offset,
                    record,
                    cat002_time,
                });
                rest = &rest[length..];
                record_offset += length;
            }
            block_offset += block_bytes.len();
        }
    }
}

/// The time of day a recorder or capture clock says.
fn clock_time_of_day(time: RecorderTime) -> Option<TimeOfDay> {
    let since_midnight = match time {
        RecorderTime::OfDay(time) => time,
        RecorderTime::SinceUnixEpoch(time) => {
            time - std::time::Duration::from_secs(
                time.as_secs() / u64::from(SECONDS_PER_DAY) * u64::from(SECONDS_PER_DAY),
            )
        }
    };
    TimeOfDay::from_seconds(since_midnight.as_secs_f64()).ok()
}

fn codec_error(offset: usize, what: &str, error: &asterix::Error) -> DecodeError {
    DecodeError {
        offset,
        kind: error.name().to_owned(),
        message: format!("{what}: {error}"),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn clock_time_of_day_of_a_capture() {
        let time = RecorderTime::SinceUnixEpoch(std::time::Duration::from_secs_f64(1_462_433_756.5));
        assert_eq!(clock_time_of_day(time).map(|time| time.seconds()), Some(27_356.5));
    }
}
