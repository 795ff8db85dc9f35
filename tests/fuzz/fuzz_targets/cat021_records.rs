//! Any bytes as the records part of a CAT021 block: the walk never panics, every accessor of a checked record is
//! a lookup that cannot fail, and a decoded record re-encodes to one that decodes to the same values and the same
//! length.
#![no_main]

use azbias_asterix::{cat021, Records, Record};
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let mut buf = [0u8; 65_536];
    for record in Records::new(cat021::CATEGORY, data) {
        let Ok(Record::Cat021(record)) = record else { break };
        let repr = cat021::Repr::parse(&record);
        let _ = repr.quality_indicators.map(|quality| (quality.nic(), quality.nacp(), quality.pic()));
        let _ = repr.high_resolution_position.map(|position| (position.latitude_deg(), position.longitude_deg()));
        let len = repr.emit(&mut buf).expect("a decoded record re-encodes");
        assert_eq!(len, repr.buffer_len());
        let again = cat021::Record::new_checked(&buf[..len]).expect("the re-encoded record decodes");
        assert_eq!(again.len(), len);
        assert_eq!(cat021::Repr::parse(&again), repr);
    }
});
