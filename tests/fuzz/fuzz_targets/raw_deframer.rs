//! Any stream bytes, in chunks whose lengths the first byte picks: no panic, and every block delivered decodes
//! completely (that is what resynchronisation promises).
#![no_main]

use azbias_core::asterix::blocks;
use azbias_core::framing::raw::RawDeframer;
use azbias_core::framing::Feed;
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let Some((&chunk_len, stream)) = data.split_first() else {
        return;
    };
    let mut deframer = RawDeframer::<1024>::new();
    for chunk in stream.chunks(usize::from(chunk_len).max(1)) {
        let mut window = chunk;
        while let Feed::Frame { payload, remaining } = deframer.feed(window) {
            let mut delivered = blocks(payload);
            let block = delivered.next().expect("one block").expect("a whole block");
            assert_eq!(usize::from(block.length()), payload.len());
            assert!(block.records().all(|record| record.is_ok()));
            window = remaining;
        }
    }
});
