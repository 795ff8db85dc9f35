//! Writing records: items as `EncodeItem`s, the shortest FSPEC, and the per-category `Record`/`Repr` macro.

use super::fspec::{fspec_len, write_fspec};
use super::{RawRecord, Uap, MAX_ITEMS};
use crate::Error;

/// Writes a fixed-length value through its `to_bytes`.
macro_rules! encode_by_bytes {
    ($($value:ty),+ $(,)?) => {$(
        impl $crate::uap::EncodeItem for $value {
            fn encoded_len(&self) -> usize {
                self.to_bytes().len()
            }
            fn encode(&self, out: &mut [u8]) {
                out.copy_from_slice(&self.to_bytes());
            }
        }
    )+};
}
pub(crate) use encode_by_bytes;

/// Something that can be written as the whole encoding of one item.
pub(crate) trait EncodeItem {
    fn encoded_len(&self) -> usize;
    /// Writes the item into `out`, which is exactly `encoded_len()` long.
    fn encode(&self, out: &mut [u8]);
}

impl<const N: usize> EncodeItem for [u8; N] {
    fn encoded_len(&self) -> usize {
        N
    }
    fn encode(&self, out: &mut [u8]) {
        out.copy_from_slice(self);
    }
}

impl EncodeItem for &[u8] {
    fn encoded_len(&self) -> usize {
        self.len()
    }
    fn encode(&self, out: &mut [u8]) {
        out.copy_from_slice(self);
    }
}

/// The items of a record to be written, indexed by FRN - 1.
pub(crate) type ItemsToEncode<'r> = [Option<&'r dyn EncodeItem>; MAX_ITEMS];

/// Bytes a record of these items takes.
pub(crate) fn encoded_record_len(items: &ItemsToEncode<'_>) -> usize {
    fspec_len(presence(items)) + items.iter().flatten().map(|item| item.encoded_len()).sum::<usize>()
}

/// Writes a record of these items into `buf` and checks that it walks cleanly against `uap` (items given as
/// bytes are only trusted once they have been sized by their structure). Returns the record's length.
pub(crate) fn encode_record(uap: &'static Uap, items: &ItemsToEncode<'_>, buf: &mut [u8]) -> Result<usize, Error> {
    let needed = encoded_record_len(items);
    if needed > usize::from(u16::MAX) {
        return Err(Error::ValueOutOfRange);
    }
    if needed > buf.len() {
        return Err(Error::BufferTooSmall {
            needed,
            available: buf.len(),
        });
    }
    let present = presence(items);
    let mut offset = fspec_len(present);
    write_fspec(present, &mut buf[..offset]);
    let mut ends = [0u16; MAX_ITEMS];
    for (end, item) in ends.iter_mut().zip(items) {
        if let Some(item) = item {
            let len = item.encoded_len();
            item.encode(&mut buf[offset..offset + len]);
            offset += len;
            *end = offset as u16;
        }
    }
    let written = RawRecord::parse(&buf[..needed], uap)?;
    // An item given as bytes must end where its own structure says it ends.
    if let Some(index) = (0..MAX_ITEMS).find(|&index| written.ends[index] != ends[index]) {
        return Err(Error::InvalidItem { frn: index as u8 + 1 });
    }

    Ok(needed)
}

/// Bit `index` set for every `Some` (FSPEC and compound primary subfield bitmaps).
pub(crate) fn presence<T>(values: &[Option<T>]) -> u64 {
    values
        .iter()
        .enumerate()
        .filter(|(_, value)| value.is_some())
        .fold(0, |bits, (index, _)| bits | 1 << index)
}

/// Length of a compound item whose subfields are all one octet (`None` for absent ones, in primary-bit order).
pub(crate) fn octet_compound_len(subfields: &[Option<u8>]) -> usize {
    // The primary subfield is laid out exactly like an FSPEC.
    fspec_len(presence(subfields)) + subfields.iter().flatten().count()
}

/// Writes a compound item of one-octet subfields into `out`, which is `octet_compound_len` long.
pub(crate) fn encode_octet_compound(subfields: &[Option<u8>], out: &mut [u8]) {
    let present = presence(subfields);
    let (primary, values) = out.split_at_mut(fspec_len(present));
    write_fspec(present, primary);
    for (slot, value) in values.iter_mut().zip(subfields.iter().flatten()) {
        *slot = *value;
    }
}

/// A record that can be pushed into a data block of its category.
pub trait EncodeRecord {
    const CATEGORY: u8;
    fn buffer_len(&self) -> usize;
    /// Writes the record at the start of `buf`; returns its length.
    fn emit(&self, buf: &mut [u8]) -> Result<usize, Error>;
}

/// Reads one item of a checked record as its typed value, by how the value is built from bytes.
macro_rules! decode_item {
    (fixed, $raw:expr, $frn:expr, $ty:ty) => {
        $raw.fixed($frn).map(<$ty>::from_bytes)
    };
    (array, $raw:expr, $frn:expr, $ty:ty) => {
        $raw.fixed($frn)
    };
    (view, $raw:expr, $frn:expr, $ty:ty) => {
        $raw.item($frn).map(<$ty>::from_checked)
    };
    (bytes, $raw:expr, $frn:expr, $ty:ty) => {
        $raw.item($frn)
    };
}
pub(crate) use decode_item;

/// Defines, for a category with one UAP, the checked view `Record` with one typed accessor per item and the
/// `Repr` with one field per item, from a single table: `FRN name: Type = kind;` where kind says how the value
/// is built from the item's bytes (`fixed`: `Type::from_bytes([u8; N])`; `array`: the bytes as `[u8; N]`;
/// `view`: `Type::from_checked(&[u8])` over the checked bytes; `bytes`: the item's bytes).
macro_rules! typed_record {
    (
        category: $category:expr, uap: $uap:expr;
        $( $(#[$meta:meta])* $frn:literal $name:ident : $ty:ty = $kind:ident; )*
    ) => {
        /// A checked view of one record: FSPEC and item structure walked, every accessor a lookup.
        #[derive(Clone, Copy, Debug)]
        pub struct Record<'a>($crate::RawRecord<'a>);

        impl<'a> Record<'a> {
            /// Checks the record at the start of `bytes` (the rest of a data block); `len()` says where it ends.
            #[inline]
            pub fn new_checked(bytes: &'a [u8]) -> Result<Self, $crate::Error> {
                $crate::RawRecord::parse(bytes, &$uap).map(Record)
            }
            /// The FSPEC walk: bytes of any item by FRN, for dumps.
            pub fn raw(&self) -> &$crate::RawRecord<'a> {
                &self.0
            }
            #[allow(clippy::len_without_is_empty)] // a record always has an FSPEC and an item
            pub fn len(&self) -> usize {
                self.0.len()
            }
            $(
                $(#[$meta])*
                #[inline]
                pub fn $name(&self) -> Option<$ty> {
                    $crate::uap::decode_item!($kind, self.0, $frn, $ty)
                }
            )*
        }

        /// Every item of a record as a typed value; `None` for an absent item.
        #[derive(Clone, Copy, Debug, Default, PartialEq)]
        pub struct Repr<'a> {
            $( $(#[$meta])* pub $name: Option<$ty>, )*
        }

        impl<'a> Repr<'a> {
            pub fn parse(record: &Record<'a>) -> Self {
                Repr { $( $name: record.$name(), )* }
            }
            /// Bytes the record takes.
            pub fn buffer_len(&self) -> usize {
                $crate::uap::encoded_record_len(&self.items())
            }
            /// Writes the record (shortest FSPEC) at the start of `buf`; returns its length. Items held as bytes
            /// are checked against their structure.
            pub fn emit(&self, buf: &mut [u8]) -> Result<usize, $crate::Error> {
                $crate::uap::encode_record(&$uap, &self.items(), buf)
            }
            fn items(&self) -> $crate::uap::ItemsToEncode<'_> {
                let mut items: $crate::uap::ItemsToEncode<'_> = [None; $crate::uap::MAX_ITEMS];
                $( items[$frn - 1] = self.$name.as_ref().map(|value| value as &dyn $crate::uap::EncodeItem); )*
                items
            }
        }

        impl $crate::EncodeRecord for Repr<'_> {
            const CATEGORY: u8 = $category;
            fn buffer_len(&self) -> usize {
                Repr::buffer_len(self)
            }
            fn emit(&self, buf: &mut [u8]) -> Result<usize, $crate::Error> {
                Repr::emit(self, buf)
            }
        }
    };
}
pub(crate) use typed_record;
