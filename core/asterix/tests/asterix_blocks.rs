//! Data blocks: iteration over a datagram, corrupt input as ordinary errors, resuming at the next block, and the
//! block writer.

use azbias_asterix::{blocks, cat034, cat048, Block, BlockWriter, DataSource, Error, Record};

const GOOD_CAT048: [u8; 6] = [0x30, 0x00, 0x06, 0x80, 0x19, 0xc9];

fn first_record_error(block: &[u8]) -> Error {
    let block = blocks(block).next().unwrap().unwrap();
    block.records().find_map(Result::err).expect("a record error")
}

#[test]
fn block_view_deconstructs_and_constructs() {
    let block = Block::new_checked(&GOOD_CAT048[..]).unwrap();
    assert_eq!(
        (block.category(), block.length(), block.records_bytes()),
        (48, 6, &[0x80, 0x19, 0xc9][..])
    );
    let mut buf = [0u8; 6];
    let mut built = Block::new_unchecked(&mut buf[..]);
    built.set_category(48);
    built.set_length(6);
    built.records_bytes_mut().copy_from_slice(&[0x80, 0x19, 0xc9]);
    assert_eq!(built.into_inner(), &GOOD_CAT048[..]);
}

#[test]
fn several_blocks_in_one_datagram() {
    let mut datagram = GOOD_CAT048.to_vec();
    datagram.extend_from_slice(&[0x22, 0x00, 0x07, 0xc0, 0x19, 0x0e, 0x01]);
    let categories: Vec<u8> = blocks(&datagram).map(|block| block.unwrap().category()).collect();
    assert_eq!(categories, [48, 34]);
    let second = blocks(&datagram).nth(1).unwrap().unwrap();
    let Some(Ok(Record::Cat034(north))) = second.records().next() else {
        panic!()
    };
    assert_eq!(north.message_type(), Some(cat034::MessageType::NORTH_MARKER));
}

#[test]
fn corrupt_headers_are_errors_and_end_the_iteration() {
    assert_eq!(
        Block::new_checked(&[0x30, 0x00][..]),
        Err(Error::TruncatedBlock {
            declared: 0,
            available: 2
        })
    );
    assert_eq!(
        Block::new_checked(&[0x30, 0x00, 0x02][..]),
        Err(Error::BlockLengthTooSmall { declared: 2 })
    );
    assert_eq!(
        Block::new_checked(&[0x30, 0x00, 0x09, 0x80][..]),
        Err(Error::TruncatedBlock {
            declared: 9,
            available: 4
        })
    );
    let mut datagram = GOOD_CAT048.to_vec();
    datagram.extend_from_slice(&[0x30, 0xff, 0xff, 0x80]);
    let mut iter = blocks(&datagram);
    assert!(iter.next().unwrap().is_ok());
    assert!(matches!(
        iter.next(),
        Some(Err(Error::TruncatedBlock {
            declared: 0xffff,
            available: 4
        }))
    ));
    assert_eq!(iter.next(), None);
}

#[test]
fn corrupt_records_are_errors_with_a_reason() {
    assert_eq!(
        first_record_error(&[0x30, 0x00, 0x05, 0xff, 0xff]),
        Error::FspecRunsPastEnd
    );
    assert_eq!(
        first_record_error(&[0x30, 0x00, 0x08, 0x01, 0x01, 0x01, 0x01, 0x00]),
        Error::FspecTooLong
    );
    assert_eq!(
        first_record_error(&[0x30, 0x00, 0x05, 0x80, 0x19]),
        Error::TruncatedItem { frn: 1 }
    );
    assert_eq!(first_record_error(&[0x30, 0x00, 0x04, 0x00]), Error::EmptyRecord);
    assert_eq!(
        first_record_error(&[0x99, 0x00, 0x05, 0x80, 0x00]),
        Error::UnknownCategory { category: 0x99 }
    );
    // CAT001 plot UAP: FRN 16 is spare.
    assert_eq!(
        first_record_error(&[0x01, 0x00, 0x07, 0x41, 0x01, 0x40, 0x00]),
        Error::UndefinedItem { frn: 16 }
    );
    assert_eq!(
        first_record_error(&[0x01, 0x00, 0x05, 0x80, 0x19]),
        Error::MissingTargetDescriptor
    );
    // Every error explains itself.
    let message = Error::TruncatedItem { frn: 4 }.to_string();
    assert!(message.contains("FRN 4"), "{message}");
}

#[test]
fn a_block_whose_records_fail_is_skipped_by_its_len() {
    let mut datagram = vec![0x30, 0x00, 0x06, 0xff, 0xff, 0xff]; // an FSPEC that runs past LEN
    datagram.extend_from_slice(&GOOD_CAT048);
    let outcomes: Vec<Vec<bool>> = blocks(&datagram)
        .map(|block| block.unwrap().records().map(|record| record.is_ok()).collect())
        .collect();
    assert_eq!(outcomes, [vec![false], vec![true]]);
}

#[test]
fn block_writer_fills_in_len() {
    let record = cat048::Repr {
        data_source: Some(DataSource { sac: 25, sic: 201 }),
        ..Default::default()
    };
    let mut buf = [0u8; 16];
    let mut writer = BlockWriter::new(&mut buf, cat048::CATEGORY).unwrap();
    assert!(writer.is_empty());
    writer.push(&record).unwrap();
    writer.push(&record).unwrap();
    assert_eq!(writer.len(), 9);
    // A record that does not fit leaves the block as it was.
    let mut small = [0u8; 8];
    let mut full = BlockWriter::new(&mut small, cat048::CATEGORY).unwrap();
    full.push(&record).unwrap();
    assert!(matches!(full.push(&record), Err(Error::BufferTooSmall { .. })));
    assert_eq!(full.finish(), &GOOD_CAT048[..]);
    assert_eq!(writer.finish(), [0x30, 0x00, 0x09, 0x80, 0x19, 0xc9, 0x80, 0x19, 0xc9]);
    let mut other = [0u8; 16];
    let mut wrong = BlockWriter::new(&mut other, cat034::CATEGORY).unwrap();
    assert_eq!(
        wrong.push(&record),
        Err(Error::CategoryMismatch { block: 34, record: 48 })
    );
    assert!(BlockWriter::new(&mut [0u8; 2], 48).is_err());
}

#[test]
fn raw_record_lists_items_for_dumps() {
    let block = Block::new_checked(&[0x30, 0x00, 0x09, 0xc0, 0x19, 0xc9, 0x35, 0x6d, 0x4d][..]).unwrap();
    let Some(Ok(record)) = block.records().next() else {
        panic!()
    };
    let listed: Vec<String> = record
        .raw()
        .items()
        .map(|(id, bytes)| format!("{id}:{bytes:02X?}"))
        .collect();
    assert_eq!(listed, ["010:[19, C9]", "140:[35, 6D, 4D]"]);
    assert_eq!(record.raw().uap().category(), 48);
}
