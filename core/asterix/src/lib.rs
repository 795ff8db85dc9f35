//! azbias-asterix: a `no_std`, allocation-free EUROCONTROL ASTERIX codec and the serial framings that carry it.
//!
//! Checked zero-copy views over data blocks and records, and typed representations, for CAT001/002 (older
//! monoradar plots and their service messages), CAT021 (ADS-B target reports), CAT034 and CAT048 (monoradar
//! service messages and target reports); [`framing`] turns serial byte streams into data blocks. It depends on
//! `libm` only; azbias-core re-exports it as `azbias_core::asterix` and `azbias_core::framing`.
//!
//! The layering follows smoltcp's `wire` module: a *view* borrows the bytes and is checked once (`new_checked`),
//! after which no accessor can panic; a *repr* holds typed values and can `parse` a view and `emit` itself
//! (`buffer_len` says how many bytes it needs). Nothing here allocates.
//!
//! # Reading
//! - [`blocks`]`(bytes)` iterates the data blocks of a byte slice (a UDP datagram, a raw recording), yielding
//!   `Result<Block<&[u8]>, Error>`. A corrupt block header ends the iteration (block LEN is the only way to
//!   find the next block); a block whose records fail does not, so a caller resumes at the next block.
//! - [`Block`]`<T: AsRef<[u8]>>`: `new_checked`, `category`, `length`, `bytes`, `records_bytes`; on
//!   `Block<&[u8]>`, `records()` iterates `Result<`[`Record`]`, Error>` ([`Records::new`] does the same for any
//!   bytes). [`Record`] is an enum over the decoded categories: `Cat001(cat001::Record)`,
//!   `Cat002(cat002::Record)`, `Cat034(cat034::Record)`, `Cat048(cat048::Record)`; an unknown category yields
//!   one `Err(Error::UnknownCategory)`. The first bad record ends the block's records (records have no length).
//! - Each `catNNN::Record<'a>` is a checked view of one record: its FSPEC and the structure of every item
//!   (fixed, extended, repetitive, compound, explicit SP/RE, random-field sequencing) have been walked. Typed
//!   accessors return `Option<value>`, `None` for an absent item. CAT048 (edition 1.32 UAP): `data_source`,
//!   `time_of_day`, `target_descriptor`, `measured_position`, `mode3a`, `flight_level`, `plot_characteristics`,
//!   `aircraft_address`, `aircraft_identification`, `bds_registers`, `track_number`, `calculated_position`,
//!   `velocity`, `track_status`, `track_quality`, `warnings`, `mode3a_confidence`, `mode_c_code`,
//!   `measured_height`, `radial_doppler`, `communications`, `acas_advisory`, `mode1`, `mode2`,
//!   `mode1_confidence`, `mode2_confidence`, `special_purpose`, `reserved_expansion`. CAT034: `data_source`,
//!   `message_type`, `time_of_day`, `sector`, `rotation_period`, `system_status`, `processing_mode`,
//!   `message_counts`, `polar_window`, `data_filter`, `source_position`, `collimation_error`, ... CAT001
//!   (plot or track UAP by I001/020 TYP, `is_track()`) and CAT002 likewise.
//! - `raw()` gives the [`RawRecord`]: `items()` lists `(ItemId, &[u8])` of every present item in FRN order,
//!   `item(frn)` / `item_by_id(ItemId::Data(40))` give one item's bytes, so a dump can print any item.
//! - `cat048::Repr`, `cat034::Repr` and `cat002::Repr` hold every item as a typed value (items without a typed
//!   value keep their checked bytes): `Repr::parse(&record)`, `repr.buffer_len()`, `repr.emit(&mut buf)`.
//!   CAT001 is read only.
//! - Item values shared by several categories live in [`item`], by concern (`scale`, `time`, `position`, `code`,
//!   `structure`): [`DataSource`], [`TimeOfDay`],
//!   [`TruncatedTimeOfDay`], [`PolarPosition`], [`CartesianPosition`], [`PolarVelocity`], [`OctalCode`],
//!   [`FlightLevel`], [`AircraftAddress`], [`Callsign`], `Sector`, `RotationPeriod`, `CollimationError`,
//!   `PolarWindow`, and the views `Extended` (FX octets), `FxSequence` (7-bit values), `Repetitive`. They keep
//!   the wire integers (exact round trips) and convert to plain units (`seconds()`, `range_m()`,
//!   `azimuth_deg()`, `flight_level()`, ...); fixed-length ones have `from_bytes` and `to_bytes`.
//!
//! # Writing
//! - [`BlockWriter`]: `BlockWriter::new(&mut buf, category)?`, `push(&repr)?` for each record ([`EncodeRecord`]),
//!   `finish()` returns the block bytes with LEN filled in. The encoder writes the shortest FSPEC and checks
//!   that what it wrote walks cleanly.
//!
//! # Errors
//! One small `Copy` enum, [`Error`], says why bytes were rejected (truncated block, LEN too small, FSPEC past
//! the end or longer than the UAP, undefined item, truncated or invalid item, unknown category, ...) or why a
//! value could not be written.

#![no_std]

mod block;
pub mod cat001;
pub mod cat002;
pub mod cat021;
pub mod cat034;
pub mod cat048;
mod error;
pub mod framing;
pub mod item;
mod uap;

pub use block::{blocks, is_decoded_category, Block, BlockWriter, Blocks, Record, Records, HEADER_LEN};
pub use error::Error;
pub use item::{
    AircraftAddress, Callsign, CartesianPosition, DataSource, FlightLevel, OctalCode, PolarPosition, PolarVelocity,
    TimeOfDay, TruncatedTimeOfDay,
};
pub use uap::{EncodeRecord, ItemId, RawRecord, Uap, MAX_ITEMS};
