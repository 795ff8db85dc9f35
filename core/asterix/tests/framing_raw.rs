//! Raw ASTERIX streams: blocks back to back, fed in arbitrary chunks, with resynchronisation after garbage.

use azbias_asterix::framing::raw::RawDeframer;
use azbias_asterix::framing::Feed;

const CAT048: [u8; 9] = [0x30, 0x00, 0x09, 0xc0, 0x19, 0xc9, 0x35, 0x6d, 0x4d];
const CAT034: [u8; 7] = [0x22, 0x00, 0x07, 0xc0, 0x19, 0x0e, 0x01];

fn blocks_of<const N: usize>(deframer: &mut RawDeframer<N>, chunk: &[u8]) -> Vec<Vec<u8>> {
    let mut blocks = Vec::new();
    let mut window = chunk;
    while let Feed::Frame { payload, remaining } = deframer.feed(window) {
        blocks.push(payload.to_vec());
        window = remaining;
    }
    blocks
}

#[test]
fn back_to_back_blocks_in_any_chunking() {
    let stream = [&CAT048[..], &CAT034, &CAT048].concat();
    for chunk_len in 1..=stream.len() {
        let mut deframer = RawDeframer::<64>::new();
        let blocks: Vec<Vec<u8>> = stream
            .chunks(chunk_len)
            .flat_map(|chunk| blocks_of(&mut deframer, chunk))
            .collect();
        assert_eq!(
            blocks,
            [CAT048.to_vec(), CAT034.to_vec(), CAT048.to_vec()],
            "chunks of {chunk_len}"
        );
        assert_eq!((deframer.stats().frames, deframer.stats().discarded_bytes), (3, 0));
    }
}

#[test]
fn resynchronises_after_garbage() {
    // Garbage that starts like a CAT048 header (LEN 12), a cut-off block, then good blocks.
    let garbage = [0x30, 0x00, 0x0c, 0xff, 0x01, 0x02, 0x7e];
    let stream = [&garbage[..], &CAT048[..5], &CAT034, &CAT048].concat();
    let mut deframer = RawDeframer::<64>::new();
    assert_eq!(blocks_of(&mut deframer, &stream), [CAT034.to_vec(), CAT048.to_vec()]);
    assert_eq!(deframer.stats().discarded_bytes, (garbage.len() + 5) as u64);
}

#[test]
fn after_garbage_a_block_waits_for_the_next_header() {
    let stream = [&[0x00, 0x30][..], &CAT034].concat();
    let mut deframer = RawDeframer::<64>::new();
    assert!(blocks_of(&mut deframer, &stream).is_empty());
    assert_eq!(blocks_of(&mut deframer, &CAT048[..3]), [CAT034.to_vec()]);
}

#[test]
fn a_block_longer_than_the_buffer_is_an_overrun_not_a_stall() {
    let mut long = vec![0x30, 0x00, 0x2a];
    long.extend(std::iter::repeat_n([0x80, 0x19, 0xc9], 13).flatten());
    let stream = [&long[..], &CAT034, &CAT048].concat();
    let mut deframer = RawDeframer::<32>::new();
    assert_eq!(blocks_of(&mut deframer, &stream), [CAT034.to_vec(), CAT048.to_vec()]);
    assert!(deframer.stats().overruns >= 1);
    // With room for it, the same block is delivered.
    let mut roomy = RawDeframer::<64>::new();
    assert_eq!(blocks_of(&mut roomy, &stream), [long, CAT034.to_vec(), CAT048.to_vec()]);
}
