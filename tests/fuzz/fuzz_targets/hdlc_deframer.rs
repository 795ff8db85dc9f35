//! Any line bytes, in chunks whose lengths the first byte picks: no panic, every frame within capacity, and the
//! counters add up.
#![no_main]

use azbias_core::framing::hdlc::HdlcDeframer;
use azbias_core::framing::Feed;
use libfuzzer_sys::fuzz_target;

const CAPACITY: usize = 512;

fuzz_target!(|data: &[u8]| {
    let Some((&chunk_len, line)) = data.split_first() else {
        return;
    };
    let mut deframer = HdlcDeframer::<CAPACITY>::new();
    let mut frames = 0;
    for chunk in line.chunks(usize::from(chunk_len).max(1)) {
        let mut window = chunk;
        while let Feed::Frame { payload, remaining } = deframer.feed(window) {
            assert!(!payload.is_empty() && payload.len() <= CAPACITY);
            frames += 1;
            window = remaining;
        }
    }
    assert_eq!(deframer.stats().frames, frames);
});
