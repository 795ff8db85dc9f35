//! Any bytes through blocks -> records -> typed values: no panic, and what decodes re-encodes to a record that
//! decodes to the same values.
#![no_main]

use azbias_core::asterix::{blocks, cat021, cat034, cat048, Record, TargetReport, TimeOfDay};
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let mut buf = [0u8; 65_536];
    for block in blocks(data) {
        let Ok(block) = block else { break };
        for record in block.records() {
            match record {
                Ok(Record::Cat048(record)) => {
                    let _ = TargetReport::from_cat048(&record);
                    let repr = cat048::Repr::parse(&record);
                    let len = repr.emit(&mut buf).expect("a decoded record re-encodes");
                    let again = cat048::Record::new_checked(&buf[..len]).expect("the re-encoded record decodes");
                    assert_eq!(cat048::Repr::parse(&again), repr);
                }
                Ok(Record::Cat034(record)) => {
                    let repr = cat034::Repr::parse(&record);
                    let len = repr.emit(&mut buf).expect("a decoded record re-encodes");
                    let again = cat034::Record::new_checked(&buf[..len]).expect("the re-encoded record decodes");
                    assert_eq!(cat034::Repr::parse(&again), repr);
                }
                Ok(Record::Cat021(record)) => {
                    let repr = cat021::Repr::parse(&record);
                    let len = repr.emit(&mut buf).expect("a decoded record re-encodes");
                    let again = cat021::Record::new_checked(&buf[..len]).expect("the re-encoded record decodes");
                    assert_eq!(cat021::Repr::parse(&again), repr);
                }
                Ok(Record::Cat001(record)) => {
                    let _ = TargetReport::from_cat001(&record, Some(TimeOfDay { raw: 0 }));
                    let _ = record.raw().items().count();
                }
                Ok(Record::Cat002(record)) => {
                    let _ = record.raw().items().count();
                }
                Err(error) => {
                    let _ = error.to_string();
                }
            }
        }
    }
});
