//! Views of structured items whose content is kept as checked bytes: FX chains, repetitions, extended items.

use crate::uap::EncodeItem;
use crate::Error;

/// A sequence of 7-bit values chained by FX (I001/030, I048/030 warning codes; I001/130, I001/210, ...), as
/// checked bytes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct FxSequence<'a> {
    bytes: &'a [u8],
}

impl<'a> FxSequence<'a> {
    /// `bytes` must be exactly one FX chain: every octet but the last has FX set.
    pub fn new_checked(bytes: &'a [u8]) -> Result<Self, Error> {
        match bytes.split_last() {
            Some((last, init)) if last & 1 == 0 && init.iter().all(|octet| octet & 1 != 0) => Ok(FxSequence { bytes }),
            _ => Err(Error::ValueOutOfRange),
        }
    }
    pub(crate) fn from_checked(bytes: &'a [u8]) -> Self {
        FxSequence { bytes }
    }
    pub fn bytes(&self) -> &'a [u8] {
        self.bytes
    }
    /// The 7-bit values (bits 8..2 of each octet).
    pub fn values(&self) -> impl Iterator<Item = u8> + 'a {
        self.bytes.iter().map(|octet| octet >> 1)
    }
}

impl EncodeItem for FxSequence<'_> {
    fn encoded_len(&self) -> usize {
        self.bytes.len()
    }
    fn encode(&self, out: &mut [u8]) {
        out.copy_from_slice(self.bytes);
    }
}

/// A repetitive item (REP, then REP elements of `N` octets), as checked bytes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Repetitive<'a, const N: usize> {
    bytes: &'a [u8],
}

impl<'a, const N: usize> Repetitive<'a, N> {
    /// `bytes` must be the whole item: REP, then REP elements.
    pub fn new_checked(bytes: &'a [u8]) -> Result<Self, Error> {
        match bytes.split_first() {
            Some((&count, elements)) if elements.len() == usize::from(count) * N => Ok(Repetitive { bytes }),
            _ => Err(Error::ValueOutOfRange),
        }
    }
    pub(crate) fn from_checked(bytes: &'a [u8]) -> Self {
        Repetitive { bytes }
    }
    pub fn bytes(&self) -> &'a [u8] {
        self.bytes
    }
    /// REP.
    pub fn len(&self) -> usize {
        self.bytes.len() / N
    }
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
    /// The elements' bytes, to be read by the element type's `from_bytes`.
    pub fn elements(&self) -> impl Iterator<Item = [u8; N]> + 'a {
        let elements = self.bytes.get(1..).unwrap_or_default().chunks_exact(N);
        elements.map(|element| core::array::from_fn(|index| element[index]))
    }
}

impl<const N: usize> EncodeItem for Repetitive<'_, N> {
    fn encoded_len(&self) -> usize {
        self.bytes.len()
    }
    fn encode(&self, out: &mut [u8]) {
        out.copy_from_slice(self.bytes);
    }
}

/// An extended item of at most `N` octets chained by FX, as on the wire (FX bits included).
///
/// An extension that is not sent reads as all zero bits, which every edition defines as the default.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct Extended<const N: usize> {
    octets: [u8; N],
    len: u8,
}

impl<const N: usize> Extended<N> {
    /// From the checked bytes of the item (1 to `N` octets).
    pub(crate) fn from_checked(bytes: &[u8]) -> Self {
        let mut octets = [0; N];
        let len = bytes.len().min(N);
        octets[..len].copy_from_slice(&bytes[..len]);
        Extended { octets, len: len as u8 }
    }

    /// From the octets' data bits (bit 1 of each is replaced by FX); at least 1 and at most `N` octets.
    pub fn new(octets: &[u8]) -> Result<Self, Error> {
        if octets.is_empty() || octets.len() > N {
            return Err(Error::ValueOutOfRange);
        }
        let mut extended = Extended::from_checked(octets);
        let last = octets.len() - 1;
        for (index, octet) in extended.octets[..octets.len()].iter_mut().enumerate() {
            *octet = (*octet & !1) | u8::from(index < last);
        }
        Ok(extended)
    }

    /// The octets sent, FX bits included.
    pub fn octets(&self) -> &[u8] {
        &self.octets[..usize::from(self.len)]
    }

    /// Octet `index` (0 = the first), 0 if that extension was not sent.
    pub fn octet(&self, index: usize) -> u8 {
        if index < usize::from(self.len) {
            self.octets[index]
        } else {
            0
        }
    }

    /// The field of octet `index` under `mask`, shifted down to bit 0.
    pub fn field(&self, index: usize, mask: u8) -> u8 {
        (self.octet(index) & mask)
            .checked_shr(mask.trailing_zeros())
            .unwrap_or(0)
    }
}

impl<const N: usize> EncodeItem for Extended<N> {
    fn encoded_len(&self) -> usize {
        usize::from(self.len)
    }
    fn encode(&self, out: &mut [u8]) {
        out.copy_from_slice(self.octets());
    }
}
