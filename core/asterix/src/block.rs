//! Data blocks: CAT, LEN, then the records of that category back to back.

use super::uap::EncodeRecord;
use super::{cat001, cat002, cat021, cat034, cat048, Error};

mod field {
    pub const CATEGORY: usize = 0;
    pub const LENGTH: core::ops::Range<usize> = 1..3;
    pub const RECORDS: usize = 3;
}

/// Length of the block header (CAT, LEN).
pub const HEADER_LEN: usize = field::RECORDS;

/// A view of one data block over a buffer that starts with it (and may continue past it).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Block<T: AsRef<[u8]>> {
    buffer: T,
}

impl<T: AsRef<[u8]>> Block<T> {
    /// A view without checks: accessors may panic until `check_len` has passed.
    pub fn new_unchecked(buffer: T) -> Self {
        Block { buffer }
    }

    /// A view whose header and LEN have been checked against the buffer.
    pub fn new_checked(buffer: T) -> Result<Self, Error> {
        let block = Block::new_unchecked(buffer);
        block.check_len()?;
        Ok(block)
    }

    /// The buffer holds the header and the LEN bytes it announces, and LEN covers the header.
    pub fn check_len(&self) -> Result<(), Error> {
        let bytes = self.buffer.as_ref();
        let Some(length) = bytes.get(field::LENGTH) else {
            return Err(Error::TruncatedBlock {
                declared: 0,
                available: bytes.len(),
            });
        };
        let declared = u16::from_be_bytes([length[0], length[1]]);
        if usize::from(declared) < HEADER_LEN {
            return Err(Error::BlockLengthTooSmall { declared });
        }
        if usize::from(declared) > bytes.len() {
            return Err(Error::TruncatedBlock {
                declared,
                available: bytes.len(),
            });
        }
        Ok(())
    }

    pub fn into_inner(self) -> T {
        self.buffer
    }

    pub fn category(&self) -> u8 {
        self.buffer.as_ref()[field::CATEGORY]
    }

    /// LEN: the length of the whole block, header included.
    pub fn length(&self) -> u16 {
        let bytes = &self.buffer.as_ref()[field::LENGTH];
        u16::from_be_bytes([bytes[0], bytes[1]])
    }

    /// The block's bytes, header included (the buffer may continue past them).
    pub fn bytes(&self) -> &[u8] {
        &self.buffer.as_ref()[..usize::from(self.length())]
    }

    /// The bytes of the records.
    pub fn records_bytes(&self) -> &[u8] {
        &self.buffer.as_ref()[field::RECORDS..usize::from(self.length())]
    }
}

impl<'a> Block<&'a [u8]> {
    /// The records, decoded by the block's category; they borrow the bytes, not the view.
    pub fn records(&self) -> Records<'a> {
        let bytes: &'a [u8] = self.buffer;
        Records::new(self.category(), &bytes[field::RECORDS..usize::from(self.length())])
    }
}

impl<T: AsRef<[u8]> + AsMut<[u8]>> Block<T> {
    pub fn set_category(&mut self, category: u8) {
        self.buffer.as_mut()[field::CATEGORY] = category;
    }

    pub fn set_length(&mut self, length: u16) {
        self.buffer.as_mut()[field::LENGTH].copy_from_slice(&length.to_be_bytes());
    }

    pub fn records_bytes_mut(&mut self) -> &mut [u8] {
        let end = usize::from(self.length());
        &mut self.buffer.as_mut()[field::RECORDS..end]
    }
}

/// The blocks of `bytes`, back to back (a UDP datagram, a raw recording).
pub fn blocks(bytes: &[u8]) -> Blocks<'_> {
    Blocks { rest: bytes }
}

/// Iterator over the data blocks of a byte slice. A corrupt block header ends it after yielding the error: there
/// is no other way to find the next block.
#[derive(Clone, Debug)]
pub struct Blocks<'a> {
    rest: &'a [u8],
}

impl<'a> Blocks<'a> {
    /// The bytes not yet iterated over (after an error: from the corrupt header on).
    pub fn remainder(&self) -> &'a [u8] {
        self.rest
    }
}

impl<'a> Iterator for Blocks<'a> {
    type Item = Result<Block<&'a [u8]>, Error>;

    fn next(&mut self) -> Option<Self::Item> {
        if self.rest.is_empty() {
            return None;
        }
        match Block::new_checked(self.rest) {
            Ok(block) => {
                let (this, rest) = self.rest.split_at(usize::from(block.length()));
                self.rest = rest;
                Some(Ok(Block::new_unchecked(this)))
            }
            Err(error) => {
                self.rest = &[];
                Some(Err(error))
            }
        }
    }
}

impl core::iter::FusedIterator for Blocks<'_> {}

/// One checked record of a decoded category.
#[derive(Clone, Copy, Debug)]
pub enum Record<'a> {
    Cat001(cat001::Record<'a>),
    Cat002(cat002::Record<'a>),
    Cat021(cat021::Record<'a>),
    Cat034(cat034::Record<'a>),
    Cat048(cat048::Record<'a>),
}

/// Whether [`Record::new_checked`] decodes records of `category`. A real LAN carries many others (weather,
/// surface movement, tracker output, ...): their blocks can be skipped whole by their length.
pub const fn is_decoded_category(category: u8) -> bool {
    matches!(
        category,
        cat001::CATEGORY | cat002::CATEGORY | cat021::CATEGORY | cat034::CATEGORY | cat048::CATEGORY
    )
}

impl<'a> Record<'a> {
    /// Checks the record of `category` at the start of `bytes`.
    #[inline]
    pub fn new_checked(category: u8, bytes: &'a [u8]) -> Result<Self, Error> {
        Ok(match category {
            cat001::CATEGORY => Record::Cat001(cat001::Record::new_checked(bytes)?),
            cat002::CATEGORY => Record::Cat002(cat002::Record::new_checked(bytes)?),
            cat021::CATEGORY => Record::Cat021(cat021::Record::new_checked(bytes)?),
            cat034::CATEGORY => Record::Cat034(cat034::Record::new_checked(bytes)?),
            cat048::CATEGORY => Record::Cat048(cat048::Record::new_checked(bytes)?),
            _ => return Err(Error::UnknownCategory { category }),
        })
    }

    /// The FSPEC walk shared by all categories: item bytes by FRN.
    pub fn raw(&self) -> &super::RawRecord<'a> {
        match self {
            Record::Cat001(record) => record.raw(),
            Record::Cat002(record) => record.raw(),
            Record::Cat021(record) => record.raw(),
            Record::Cat034(record) => record.raw(),
            Record::Cat048(record) => record.raw(),
        }
    }
}

/// Iterator over the records of a block. The first error ends it: without a record length there is no way to
/// find the next record, so the caller goes on with the next block.
#[derive(Clone, Debug)]
pub struct Records<'a> {
    category: u8,
    rest: &'a [u8],
}

impl<'a> Records<'a> {
    /// The records of `category` in `bytes` (the records part of a block).
    pub fn new(category: u8, bytes: &'a [u8]) -> Self {
        Records { category, rest: bytes }
    }
}

impl<'a> Iterator for Records<'a> {
    type Item = Result<Record<'a>, Error>;

    #[inline]
    fn next(&mut self) -> Option<Self::Item> {
        if self.rest.is_empty() {
            return None;
        }
        match Record::new_checked(self.category, self.rest) {
            Ok(record) => {
                self.rest = &self.rest[record.raw().len()..];
                Some(Ok(record))
            }
            Err(error) => {
                self.rest = &[];
                Some(Err(error))
            }
        }
    }
}

impl core::iter::FusedIterator for Records<'_> {}

/// Writes one data block: header, then records pushed one by one; `finish` fills in LEN.
#[derive(Debug)]
pub struct BlockWriter<'b> {
    buf: &'b mut [u8],
    category: u8,
    len: usize,
}

impl<'b> BlockWriter<'b> {
    pub fn new(buf: &'b mut [u8], category: u8) -> Result<Self, Error> {
        if buf.len() < HEADER_LEN {
            return Err(Error::BufferTooSmall {
                needed: HEADER_LEN,
                available: buf.len(),
            });
        }
        Ok(BlockWriter {
            buf,
            category,
            len: HEADER_LEN,
        })
    }

    /// Appends a record. A record that does not fit (the buffer, or LEN's 65 535 bytes) leaves the block as it
    /// was.
    pub fn push<R: EncodeRecord>(&mut self, record: &R) -> Result<(), Error> {
        if R::CATEGORY != self.category {
            return Err(Error::CategoryMismatch {
                block: self.category,
                record: R::CATEGORY,
            });
        }
        let needed = self.len + record.buffer_len();
        if needed > usize::from(u16::MAX) {
            return Err(Error::ValueOutOfRange);
        }
        self.len += record.emit(&mut self.buf[self.len..])?;
        Ok(())
    }

    /// Bytes written so far, header included.
    pub fn len(&self) -> usize {
        self.len
    }

    /// No record yet.
    pub fn is_empty(&self) -> bool {
        self.len == HEADER_LEN
    }

    /// The finished block.
    pub fn finish(self) -> &'b [u8] {
        let bytes = &mut self.buf[..self.len];
        let mut block = Block::new_unchecked(&mut *bytes);
        block.set_category(self.category);
        // `push` keeps len within u16.
        block.set_length(self.len as u16);
        bytes
    }
}
