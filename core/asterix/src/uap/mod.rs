//! User Application Profiles: the item at each FRN and how its length follows from its bytes.
//!
//! ASTERIX records carry no length: the only way to find where a record (and the next one) starts is to walk
//! the FSPEC ([`fspec`]) and size every announced item by its structure ([`walk`]). [`RawRecord::parse`] does
//! that walk once and keeps the offsets, so that typed accessors are slice lookups that cannot fail. [`encode`]
//! writes records back, and checks them by walking what it wrote.

use core::fmt;

mod encode;
mod fspec;
mod walk;

pub use encode::EncodeRecord;
pub(crate) use encode::{
    decode_item, encode_by_bytes, encode_octet_compound, encode_record, encoded_record_len, octet_compound_len,
    presence, typed_record, EncodeItem, ItemsToEncode,
};
pub(crate) use fspec::{fspec_len, write_fspec};
pub(crate) use walk::compound_subfield;
pub use walk::RawRecord;

/// The most items a UAP of the categories decoded here has (CAT021 edition 2.x: 49, seven FSPEC octets). The
/// FSPEC bitmap is a `u64`.
pub const MAX_ITEMS: usize = 49;

/// Bits per FSPEC octet that announce items; bit 1 is FX.
pub(crate) const FRNS_PER_FSPEC_OCTET: usize = 7;

/// The FX bit of FSPEC octets, extended items and compound primary subfields.
pub(crate) const FX: u8 = 0x01;

/// How an item's length follows from its bytes.
#[derive(Clone, Copy, Debug)]
pub(crate) enum Format {
    Fixed(u8),
    /// Octets chained by FX in bit 1 (ASTERIX "extended" and "repetitive fx"); `max_octets` is what the
    /// edition defines, 0 for no bound.
    Extended {
        max_octets: u8,
    },
    /// REP octet, then REP elements of `element_len` bytes.
    Repetitive {
        element_len: u8,
    },
    /// Primary subfield bitmap (7 subfields and FX per octet), then the present subfields in order; `None` marks
    /// a spare subfield position.
    Compound(&'static [Option<Format>]),
    /// LEN octet that counts itself, then LEN - 1 bytes (SP and RE).
    Explicit,
    /// CAT001/CAT002 random field sequencing: N, then N times an FRN octet and that item.
    RandomFieldSequencing,
}

/// Which item an FRN stands for: a numbered data item, or one of the special fields.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ItemId {
    /// A numbered data item, e.g. `Data(40)` for I048/040.
    Data(u16),
    SpecialPurpose,
    ReservedExpansion,
    RandomFieldSequencing,
}

impl fmt::Display for ItemId {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match *self {
            ItemId::Data(number) => write!(f, "{number:03}"),
            ItemId::SpecialPurpose => f.write_str("SP"),
            ItemId::ReservedExpansion => f.write_str("RE"),
            ItemId::RandomFieldSequencing => f.write_str("RFS"),
        }
    }
}

/// One position of a UAP.
#[derive(Clone, Copy, Debug)]
pub(crate) struct UapItem {
    pub id: ItemId,
    pub format: Format,
}

/// A User Application Profile: the item at each FRN (index FRN - 1), `None` for a spare position.
#[derive(Debug)]
pub struct Uap {
    pub(crate) category: u8,
    pub(crate) items: &'static [Option<UapItem>],
}

impl Uap {
    pub fn category(&self) -> u8 {
        self.category
    }

    /// The item at `frn`, `None` for a spare position or one beyond the UAP.
    pub fn item_id(&self, frn: u8) -> Option<ItemId> {
        self.entry(frn).map(|entry| entry.id)
    }

    /// The FRN of an item, if the UAP has it.
    pub fn frn_of(&self, id: ItemId) -> Option<u8> {
        let index = self
            .items
            .iter()
            .position(|entry| entry.is_some_and(|entry| entry.id == id))?;
        Some(index as u8 + 1)
    }

    pub(crate) fn entry(&self, frn: u8) -> Option<UapItem> {
        *self.items.get(usize::from(frn).checked_sub(1)?)?
    }

    pub(crate) fn max_fspec_octets(&self) -> usize {
        self.items.len().div_ceil(FRNS_PER_FSPEC_OCTET)
    }
}

/// `Item::data(1)` etc. in UAP tables.
pub(crate) const fn data(number: u16, format: Format) -> Option<UapItem> {
    Some(UapItem {
        id: ItemId::Data(number),
        format,
    })
}

pub(crate) const fn special(id: ItemId, format: Format) -> Option<UapItem> {
    Some(UapItem { id, format })
}
