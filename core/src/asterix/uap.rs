//! User Application Profiles, the FSPEC, and the structural walk of a record.
//!
//! ASTERIX records carry no length: the only way to find where a record (and the next one) starts is to walk
//! the FSPEC and size every announced item by its structure. [`RawRecord::parse`] does that walk once and keeps
//! the offsets, so that typed accessors are slice lookups that cannot fail.

use super::Error;
use core::fmt;

/// The most items a UAP of the categories decoded here has (CAT048: 28). The FSPEC bitmap is a `u32`.
pub const MAX_ITEMS: usize = 28;

/// Bits per FSPEC octet that announce items; bit 1 is FX.
const FRNS_PER_FSPEC_OCTET: usize = 7;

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

    fn entry(&self, frn: u8) -> Option<UapItem> {
        *self.items.get(usize::from(frn).checked_sub(1)?)?
    }

    fn max_fspec_octets(&self) -> usize {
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

/// Why an item could not be sized.
enum ItemFault {
    Truncated,
    Invalid,
}

impl ItemFault {
    fn at(self, frn: u8) -> Error {
        match self {
            ItemFault::Truncated => Error::TruncatedItem { frn },
            ItemFault::Invalid => Error::InvalidItem { frn },
        }
    }
}

/// Length of the octet chain at the start of `bytes` whose octets have FX set except the last.
#[inline]
fn fx_chain_len(bytes: &[u8], max_octets: u8) -> Result<usize, ItemFault> {
    let end = bytes
        .iter()
        .position(|octet| octet & FX == 0)
        .ok_or(ItemFault::Truncated)?;
    if max_octets != 0 && end >= usize::from(max_octets) {
        return Err(ItemFault::Invalid);
    }
    Ok(end + 1)
}

/// Length of the item of `format` at the start of `bytes`.
#[inline]
fn item_len(format: Format, bytes: &[u8], uap: &Uap) -> Result<usize, ItemFault> {
    let len = match format {
        Format::Fixed(len) => usize::from(len),
        Format::Extended { max_octets } => fx_chain_len(bytes, max_octets)?,
        Format::Repetitive { element_len } => {
            let repetitions = *bytes.first().ok_or(ItemFault::Truncated)?;
            1 + usize::from(repetitions) * usize::from(element_len)
        }
        Format::Compound(subfields) => compound_len(bytes, subfields)?,
        Format::Explicit => match bytes.first() {
            None => return Err(ItemFault::Truncated),
            Some(0) => return Err(ItemFault::Invalid),
            Some(&len) => usize::from(len),
        },
        Format::RandomFieldSequencing => random_fields_len(bytes, uap, |_, _, _| Ok(()))?,
    };
    if len > bytes.len() {
        return Err(ItemFault::Truncated);
    }
    Ok(len)
}

/// Walks a compound item: returns its length.
fn compound_len(bytes: &[u8], subfields: &'static [Option<Format>]) -> Result<usize, ItemFault> {
    for_each_subfield(bytes, subfields, |_, _| {})
}

/// Calls `visit(index, byte range)` for every present subfield of the compound item at the start of `bytes`,
/// in order, and returns the length of the whole item.
fn for_each_subfield(
    bytes: &[u8],
    subfields: &'static [Option<Format>],
    mut visit: impl FnMut(usize, core::ops::Range<usize>),
) -> Result<usize, ItemFault> {
    let primary_len = fx_chain_len(bytes, subfields.len().div_ceil(FRNS_PER_FSPEC_OCTET) as u8)?;
    let mut offset = primary_len;
    for (octet_index, octet) in bytes[..primary_len].iter().enumerate() {
        for bit in 0..FRNS_PER_FSPEC_OCTET {
            if octet & (0x80 >> bit) == 0 {
                continue;
            }
            let index = octet_index * FRNS_PER_FSPEC_OCTET + bit;
            let format = subfields.get(index).copied().flatten().ok_or(ItemFault::Invalid)?;
            // Subfields are never random-field sequences, so no UAP is needed to size them.
            let len = item_len(format, &bytes[offset..], &NO_UAP)?;
            visit(index, offset..offset + len);
            offset += len;
        }
    }
    Ok(offset)
}

/// A UAP without items, for sizing compound subfields (which cannot be random-field sequences).
static NO_UAP: Uap = Uap {
    category: 0,
    items: &[],
};

/// The bytes of subfield `index` (0-based, in primary-bit order) of a compound item, if present.
pub(crate) fn compound_subfield<'a>(
    item: &'a [u8],
    subfields: &'static [Option<Format>],
    index: usize,
) -> Option<&'a [u8]> {
    let mut found = None;
    for_each_subfield(item, subfields, |visited, range| {
        if visited == index {
            found = Some(range);
        }
    })
    .ok()?;
    item.get(found?)
}

/// Walks a random-field-sequencing item, calling `visit(frn, start, end)` for every field; returns its length.
fn random_fields_len(
    bytes: &[u8],
    uap: &Uap,
    mut visit: impl FnMut(u8, usize, usize) -> Result<(), ItemFault>,
) -> Result<usize, ItemFault> {
    let count = *bytes.first().ok_or(ItemFault::Truncated)?;
    let mut offset = 1;
    for _ in 0..count {
        let frn = *bytes.get(offset).ok_or(ItemFault::Truncated)?;
        let entry = uap.entry(frn).ok_or(ItemFault::Invalid)?;
        if matches!(entry.format, Format::RandomFieldSequencing) {
            return Err(ItemFault::Invalid);
        }
        let start = offset + 1;
        let len = item_len(entry.format, bytes.get(start..).ok_or(ItemFault::Truncated)?, uap)?;
        visit(frn, start, start + len)?;
        offset = start + len;
    }
    Ok(offset)
}

/// A record whose FSPEC and item structure have been checked: the bytes of every present item are known.
#[derive(Clone, Copy)]
pub struct RawRecord<'a> {
    bytes: &'a [u8],
    uap: &'static Uap,
    /// Bit FRN - 1 set for every item the FSPEC announces.
    announced: u32,
    /// Bit FRN - 1 set for every item carried inside the random-field sequence (CAT001, CAT002).
    in_random_fields: u32,
    fspec_len: u8,
    /// Where each announced item ends (index FRN - 1); it starts where the announced item before it ends. Only
    /// ends are kept so that the view stays small: records are decoded by the million.
    ends: [u16; MAX_ITEMS],
}

impl fmt::Debug for RawRecord<'_> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("RawRecord")
            .field("category", &self.uap.category)
            .field("bytes", &self.bytes)
            .field("announced", &format_args!("{:#x}", self.announced))
            .field("in_random_fields", &format_args!("{:#x}", self.in_random_fields))
            .finish()
    }
}

impl<'a> RawRecord<'a> {
    /// Walks the record at the start of `bytes` (the rest of a data block) against `uap`. The record's length
    /// is `record.len()`; the next record starts there.
    #[inline]
    pub fn parse(bytes: &'a [u8], uap: &'static Uap) -> Result<Self, Error> {
        let (announced, fspec_len) = read_fspec(bytes, uap.max_fspec_octets())?;
        let mut in_random_fields = 0u32;
        let mut ends = [0u16; MAX_ITEMS];
        let mut offset = fspec_len;
        let mut remaining = announced;
        while remaining != 0 {
            let index = remaining.trailing_zeros() as usize;
            remaining &= remaining - 1;
            let frn = index as u8 + 1;
            let entry = uap.entry(frn).ok_or(Error::UndefinedItem { frn })?;
            let rest = &bytes[offset..];
            let len = match entry.format {
                Format::Fixed(len) if usize::from(len) <= rest.len() => Ok(usize::from(len)),
                Format::RandomFieldSequencing => random_fields_len(rest, uap, |field_frn, _, _| {
                    let bit = 1 << (field_frn - 1);
                    // An item may be sent once, either announced by the FSPEC or in the random-field sequence.
                    if (announced | in_random_fields) & bit != 0 {
                        return Err(ItemFault::Invalid);
                    }
                    in_random_fields |= bit;
                    Ok(())
                }),
                format => item_len(format, rest, uap),
            }
            .map_err(|fault| fault.at(frn))?;
            offset += len;
            // Offsets fit: a block, and so a record, is at most 65 535 bytes long.
            ends[index] = offset as u16;
        }
        Ok(RawRecord {
            bytes: &bytes[..offset],
            uap,
            announced,
            in_random_fields,
            fspec_len: fspec_len as u8,
            ends,
        })
    }

    /// The record's bytes, FSPEC included.
    pub fn bytes(&self) -> &'a [u8] {
        self.bytes
    }

    #[allow(clippy::len_without_is_empty)] // a record always has an FSPEC and an item
    pub fn len(&self) -> usize {
        self.bytes.len()
    }

    pub fn uap(&self) -> &'static Uap {
        self.uap
    }

    pub fn category(&self) -> u8 {
        self.uap.category
    }

    pub fn is_present(&self, frn: u8) -> bool {
        frn != 0 && usize::from(frn) <= MAX_ITEMS && (self.announced | self.in_random_fields) & (1 << (frn - 1)) != 0
    }

    /// The bytes of the item at `frn` (its whole encoding: FX octets, REP or LEN included), if present.
    #[inline]
    pub fn item(&self, frn: u8) -> Option<&'a [u8]> {
        let index = usize::from(frn.checked_sub(1)?);
        let bit = 1u32.checked_shl(index as u32)?;
        if self.announced & bit != 0 {
            self.announced_item(index)
        } else if self.in_random_fields & bit != 0 {
            self.random_field(frn)
        } else {
            None
        }
    }

    /// An item the FSPEC announced (index FRN - 1).
    #[inline]
    fn announced_item(&self, index: usize) -> Option<&'a [u8]> {
        let before = self.announced & ((1 << index) - 1);
        let start = match before {
            0 => usize::from(self.fspec_len),
            _ => usize::from(self.ends[(u32::BITS - 1 - before.leading_zeros()) as usize]),
        };
        self.bytes.get(start..usize::from(*self.ends.get(index)?))
    }

    /// An item carried in the random-field sequence: found by walking it again (CAT001/CAT002 only, and rare).
    #[cold]
    fn random_field(&self, frn: u8) -> Option<&'a [u8]> {
        let sequence_frn = self.uap.frn_of(ItemId::RandomFieldSequencing)?;
        let sequence = self.announced_item(usize::from(sequence_frn - 1))?;
        let mut found = None;
        let walk = random_fields_len(sequence, self.uap, |field_frn, start, end| {
            if field_frn == frn {
                found = Some(start..end);
            }
            Ok(())
        });
        walk.ok()?;
        sequence.get(found?)
    }

    /// The bytes of item `id`, if the UAP has it and it is present.
    pub fn item_by_id(&self, id: ItemId) -> Option<&'a [u8]> {
        self.item(self.uap.frn_of(id)?)
    }

    /// A fixed-length item as an array (`None` if absent).
    #[inline]
    pub(crate) fn fixed<const N: usize>(&self, frn: u8) -> Option<[u8; N]> {
        self.item(frn)?.try_into().ok()
    }

    /// The present items in FRN order, with their bytes.
    pub fn items(&self) -> impl Iterator<Item = (ItemId, &'a [u8])> + '_ {
        (1..=MAX_ITEMS as u8).filter_map(move |frn| Some((self.uap.item_id(frn)?, self.item(frn)?)))
    }
}

/// Reads the FSPEC at the start of `bytes`: the bitmap of announced FRNs (bit FRN - 1) and its length.
#[inline]
fn read_fspec(bytes: &[u8], max_octets: usize) -> Result<(u32, usize), Error> {
    let mut announced = 0u32;
    for (index, &octet) in bytes.iter().enumerate() {
        if index >= max_octets {
            return Err(Error::FspecTooLong);
        }
        // Bit 8 announces the octet's first FRN; reversing puts it at bit 0 and leaves FX at bit 7.
        announced |= u32::from(octet.reverse_bits() & 0x7f) << (index * FRNS_PER_FSPEC_OCTET);
        if octet & FX == 0 {
            if announced == 0 {
                return Err(Error::EmptyRecord);
            }
            return Ok((announced, index + 1));
        }
    }
    Err(Error::FspecRunsPastEnd)
}

/// Length of the shortest FSPEC announcing `present` (bit FRN - 1).
pub(crate) fn fspec_len(present: u32) -> usize {
    let highest_frn = (u32::BITS - present.leading_zeros()) as usize;
    highest_frn.div_ceil(FRNS_PER_FSPEC_OCTET).max(1)
}

/// Writes the shortest FSPEC announcing `present` into `out`, which is `fspec_len(present)` long.
pub(crate) fn write_fspec(present: u32, out: &mut [u8]) {
    let last = out.len().saturating_sub(1);
    for (index, octet) in out.iter_mut().enumerate() {
        let frns = (present >> (index * FRNS_PER_FSPEC_OCTET)) as u8 & 0x7f;
        *octet = frns.reverse_bits() | if index < last { FX } else { 0 };
    }
}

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
pub(crate) fn presence<T>(values: &[Option<T>]) -> u32 {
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
        pub struct Record<'a>($crate::asterix::RawRecord<'a>);

        impl<'a> Record<'a> {
            /// Checks the record at the start of `bytes` (the rest of a data block); `len()` says where it ends.
            #[inline]
            pub fn new_checked(bytes: &'a [u8]) -> Result<Self, $crate::asterix::Error> {
                $crate::asterix::RawRecord::parse(bytes, &$uap).map(Record)
            }
            /// The FSPEC walk: bytes of any item by FRN, for dumps.
            pub fn raw(&self) -> &$crate::asterix::RawRecord<'a> {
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
                    $crate::asterix::uap::decode_item!($kind, self.0, $frn, $ty)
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
                $crate::asterix::uap::encoded_record_len(&self.items())
            }
            /// Writes the record (shortest FSPEC) at the start of `buf`; returns its length. Items held as bytes
            /// are checked against their structure.
            pub fn emit(&self, buf: &mut [u8]) -> Result<usize, $crate::asterix::Error> {
                $crate::asterix::uap::encode_record(&$uap, &self.items(), buf)
            }
            fn items(&self) -> $crate::asterix::uap::ItemsToEncode<'_> {
                let mut items: $crate::asterix::uap::ItemsToEncode<'_> = [None; $crate::asterix::uap::MAX_ITEMS];
                $( items[$frn - 1] = self.$name.as_ref().map(|value| value as &dyn $crate::asterix::uap::EncodeItem); )*
                items
            }
        }

        impl $crate::asterix::EncodeRecord for Repr<'_> {
            const CATEGORY: u8 = $category;
            fn buffer_len(&self) -> usize {
                Repr::buffer_len(self)
            }
            fn emit(&self, buf: &mut [u8]) -> Result<usize, $crate::asterix::Error> {
                Repr::emit(self, buf)
            }
        }
    };
}
pub(crate) use typed_record;
