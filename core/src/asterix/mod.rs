//! EUROCONTROL ASTERIX: checked zero-copy views over data blocks and records, and typed representations.
//!
//! The layering follows smoltcp's `wire` module: a *view* borrows the bytes and is checked once (`new_checked`),
//! after which no accessor can panic; a *repr* holds typed values and can `parse` a view and `emit` itself
//! (`buffer_len` says how many bytes it needs). Nothing here allocates.
//!
//! # Reading
//! - [`blocks`]`(bytes)` iterates the data blocks of a byte slice (a UDP datagram, a raw recording), yielding
//!   `Result<Block<&[u8]>, Error>`. A block whose header is corrupt ends the iteration (block LEN is the only
//!   way to find the next block); a block whose records fail does not, so a caller resumes at the next block.
//! - [`Block`]`<T: AsRef<[u8]>>`: `new_checked`, `category`, `length`, `records_bytes`, and `records()`, which
//!   iterates `Result<`[`Record`]`, Error>`. [`Record`] is an enum over the decoded categories:
//!   `Cat001(cat001::Record)`, `Cat002(cat002::Record)`, `Cat034(cat034::Record)`, `Cat048(cat048::Record)`.
//!   An unknown category yields one `Err(Error::UnknownCategory)` and ends.
//! - Each `catNNN::Record<'a>` is a checked view of one record: its FSPEC and the structure of every item have
//!   been walked. Typed accessors return `Option<value>` (absent items are `None`), e.g. for CAT048
//!   `data_source()`, `time_of_day()`, `target_descriptor()`, `measured_position()`, `mode3a()`,
//!   `flight_level()`, `aircraft_address()`, `aircraft_identification()`, `track_number()`, ...;
//!   `raw()` gives the [`RawRecord`] with the bytes of any item by FRN (`item(frn)`), so every item,
//!   typed or not, can be printed.
//! - `catNNN::Repr<'a>` holds every item of a record as a typed value (items without a typed value keep their
//!   validated bytes): `Repr::parse(&record)`, `repr.buffer_len()`, `repr.emit(&mut buf)`.
//! - [`TargetReport`] summarises a CAT048 or CAT001 record in plain units for the estimator:
//!   `TargetReport::from_cat048(&record)`, `TargetReport::from_cat001(&record, time_reference)`.
//! - Item values shared by several categories live in [`item`]: [`DataSource`], [`TimeOfDay`],
//!   [`PolarPosition`], [`OctalCode`], [`FlightLevel`], [`AircraftAddress`], [`Callsign`], ...; they keep the wire
//!   integers (exact round trips) and convert to plain units (`seconds()`, `range_m()`, `azimuth_deg()`, ...).
//!
//! # Writing
//! - [`BlockWriter`]: `BlockWriter::new(&mut buf, category)?`, `push(&repr)?` for each record, `finish()` returns
//!   the block bytes with LEN filled in.
//!
//! # Errors
//! One small `Copy` enum, [`Error`], says why bytes were rejected (truncated block, LEN mismatch, FSPEC past the
//! end, unknown category, undefined item, ...).

mod block;
pub mod cat001;
pub mod cat002;
pub mod cat034;
pub mod cat048;
mod error;
pub mod item;
mod report;
mod uap;

pub use block::{blocks, Block, BlockWriter, Blocks, Record, Records, HEADER_LEN};
pub use error::Error;
pub use item::{
    AircraftAddress, Callsign, CartesianPosition, DataSource, FlightLevel, OctalCode, PolarPosition, PolarVelocity,
    TimeOfDay, TruncatedTimeOfDay,
};
pub use report::TargetReport;
pub use uap::{EncodeRecord, ItemId, RawRecord, Uap, MAX_ITEMS};
