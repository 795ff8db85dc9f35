//! The FSPEC: which FRNs a record carries, seven per octet with FX in bit 1.

use super::{FRNS_PER_FSPEC_OCTET, FX};
use crate::Error;

/// Reads the FSPEC at the start of `bytes`: the bitmap of announced FRNs (bit FRN - 1) and its length.
#[inline]
pub(crate) fn read_fspec(bytes: &[u8], max_octets: usize) -> Result<(u64, usize), Error> {
    let mut announced = 0u64;
    for (index, &octet) in bytes.iter().enumerate() {
        if index >= max_octets {
            return Err(Error::FspecTooLong);
        }
        // Bit 8 announces the octet's first FRN; reversing puts it at bit 0 and leaves FX at bit 7.
        announced |= u64::from(octet.reverse_bits() & 0x7f) << (index * FRNS_PER_FSPEC_OCTET);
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
pub(crate) fn fspec_len(present: u64) -> usize {
    let highest_frn = (u64::BITS - present.leading_zeros()) as usize;
    highest_frn.div_ceil(FRNS_PER_FSPEC_OCTET).max(1)
}

/// Writes the shortest FSPEC announcing `present` into `out`, which is `fspec_len(present)` long.
pub(crate) fn write_fspec(present: u64, out: &mut [u8]) {
    let last = out.len().saturating_sub(1);
    for (index, octet) in out.iter_mut().enumerate() {
        let frns = (present >> (index * FRNS_PER_FSPEC_OCTET)) as u8 & 0x7f;
        *octet = frns.reverse_bits() | if index < last { FX } else { 0 };
    }
}
