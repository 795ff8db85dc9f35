use core::fmt;

/// Why bytes were rejected as ASTERIX, or why a value could not be written.
///
/// `frn` is the field reference number of the item in the category's UAP (1-based, the FSPEC bit order).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[non_exhaustive]
pub enum Error {
    /// Fewer than the 3 bytes of a block header (CAT, LEN; `declared` is then 0), or LEN says the block is
    /// longer than the bytes.
    TruncatedBlock { declared: u16, available: usize },
    /// LEN is smaller than the block header itself.
    BlockLengthTooSmall { declared: u16 },
    /// The category has no decoder here.
    UnknownCategory { category: u8 },
    /// The FSPEC still has its FX bit set at the end of the block.
    FspecRunsPastEnd,
    /// The FSPEC has more octets than the category's UAP has items for.
    FspecTooLong,
    /// The FSPEC announces no item at all.
    EmptyRecord,
    /// The FSPEC announces an FRN that the UAP leaves spare or that is beyond it.
    UndefinedItem { frn: u8 },
    /// The item runs past the end of the block, or its own structure (FX chain, REP, LEN) is inconsistent.
    TruncatedItem { frn: u8 },
    /// An item's value is outside what the specification allows (e.g. an extended item longer than its
    /// edition defines, a compound subfield that does not exist).
    InvalidItem { frn: u8 },
    /// The CAT001 record has no I001/020, so neither its plot nor its track UAP can be chosen.
    MissingTargetDescriptor,
    /// A summary needs an item the record does not have (`item` is the item number, e.g. 40 for I048/040).
    MissingItem { item: u16 },
    /// The output buffer is too small for what is being written.
    BufferTooSmall { needed: usize, available: usize },
    /// A value to be written does not fit its field (e.g. more than 255 repetitions, a character outside the
    /// ICAO 6-bit alphabet, a block longer than 65 535 bytes).
    ValueOutOfRange,
    /// A record was pushed into a block of another category.
    CategoryMismatch { block: u8, record: u8 },
}

impl Error {
    /// The variant's stable snake_case name, for counters and machine-readable output (`TruncatedItem { frn: 3 }`
    /// is `truncated_item`). Names never change once published; new variants get new names.
    pub fn name(&self) -> &'static str {
        match self {
            Error::TruncatedBlock { .. } => "truncated_block",
            Error::BlockLengthTooSmall { .. } => "block_length_too_small",
            Error::UnknownCategory { .. } => "unknown_category",
            Error::FspecRunsPastEnd => "fspec_runs_past_end",
            Error::FspecTooLong => "fspec_too_long",
            Error::EmptyRecord => "empty_record",
            Error::UndefinedItem { .. } => "undefined_item",
            Error::TruncatedItem { .. } => "truncated_item",
            Error::InvalidItem { .. } => "invalid_item",
            Error::MissingTargetDescriptor => "missing_target_descriptor",
            Error::MissingItem { .. } => "missing_item",
            Error::BufferTooSmall { .. } => "buffer_too_small",
            Error::ValueOutOfRange => "value_out_of_range",
            Error::CategoryMismatch { .. } => "category_mismatch",
        }
    }
}

impl fmt::Display for Error {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match *self {
            Error::TruncatedBlock { declared, available } => {
                write!(f, "truncated data block: LEN {declared}, {available} bytes available")
            }
            Error::BlockLengthTooSmall { declared } => {
                write!(f, "block LEN {declared} is shorter than its header")
            }
            Error::UnknownCategory { category } => write!(f, "unknown ASTERIX category {category}"),
            Error::FspecRunsPastEnd => f.write_str("FSPEC runs past the end of the block"),
            Error::FspecTooLong => f.write_str("FSPEC is longer than the UAP"),
            Error::EmptyRecord => f.write_str("record announces no item"),
            Error::UndefinedItem { frn } => write!(f, "FSPEC announces undefined item FRN {frn}"),
            Error::TruncatedItem { frn } => {
                write!(f, "item FRN {frn} runs past the end of the block")
            }
            Error::InvalidItem { frn } => {
                write!(f, "item FRN {frn} has an invalid value or structure")
            }
            Error::MissingTargetDescriptor => f.write_str("CAT001 record without I001/020: UAP cannot be chosen"),
            Error::MissingItem { item } => write!(f, "record lacks item {item:03}"),
            Error::BufferTooSmall { needed, available } => {
                write!(f, "buffer too small: {needed} bytes needed, {available} available")
            }
            Error::ValueOutOfRange => f.write_str("value does not fit its ASTERIX field"),
            Error::CategoryMismatch { block, record } => {
                write!(f, "CAT{record:03} record in a CAT{block:03} block")
            }
        }
    }
}

impl core::error::Error for Error {}
