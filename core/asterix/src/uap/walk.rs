//! The structural walk of a record: every announced item sized by its format, the ends kept for lookups.

use super::fspec::read_fspec;
use super::{Format, ItemId, Uap, FRNS_PER_FSPEC_OCTET, FX, MAX_ITEMS};
use crate::Error;
use core::fmt;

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
    announced: u64,
    /// Bit FRN - 1 set for every item carried inside the random-field sequence (CAT001, CAT002).
    in_random_fields: u64,
    fspec_len: u8,
    /// Where each announced item ends (index FRN - 1); it starts where the announced item before it ends. Only
    /// ends are kept so that the view stays small: records are decoded by the million.
    pub(crate) ends: [u16; MAX_ITEMS],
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
        let mut in_random_fields = 0u64;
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
                    let bit = 1u64 << (field_frn - 1);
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
        frn != 0 && usize::from(frn) <= MAX_ITEMS && (self.announced | self.in_random_fields) & (1u64 << (frn - 1)) != 0
    }

    /// The bytes of the item at `frn` (its whole encoding: FX octets, REP or LEN included), if present.
    #[inline]
    pub fn item(&self, frn: u8) -> Option<&'a [u8]> {
        let index = usize::from(frn.checked_sub(1)?);
        let bit = 1u64.checked_shl(index as u32)?;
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
        let before = self.announced & ((1u64 << index) - 1);
        let start = match before {
            0 => usize::from(self.fspec_len),
            _ => usize::from(self.ends[(u64::BITS - 1 - before.leading_zeros()) as usize]),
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
