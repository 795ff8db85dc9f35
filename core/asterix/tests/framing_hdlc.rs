//! HDLC framing: CRC check value, a hand-checked frame, and deframing of arbitrary chunks with line errors.

use azbias_asterix::framing::hdlc::{encode_frame, max_encoded_len, HdlcDeframer, ESCAPE, FLAG};
use azbias_asterix::framing::{crc16_x25, DeframerStats, Error, Feed};

/// A CAT048 block whose data contains both bytes that must be escaped.
const BLOCK: [u8; 6] = [0x30, 0x00, 0x06, 0x80, 0x7e, 0x7d];

fn frames_of<const N: usize>(deframer: &mut HdlcDeframer<N>, chunk: &[u8]) -> Vec<Vec<u8>> {
    let mut frames = Vec::new();
    let mut window = chunk;
    while let Feed::Frame { payload, remaining } = deframer.feed(window) {
        frames.push(payload.to_vec());
        window = remaining;
    }
    frames
}

fn encoded(payload: &[u8]) -> Vec<u8> {
    let mut out = vec![0u8; max_encoded_len(payload.len())];
    let len = encode_frame(payload, &mut out).unwrap();
    out.truncate(len);
    out
}

#[test]
fn crc_check_value() {
    assert_eq!(crc16_x25(b"123456789"), 0x906e);
}

#[test]
fn encoder_escapes_flags_and_escapes_and_appends_fcs_low_byte_first() {
    let frame = encoded(&BLOCK);
    let fcs = crc16_x25(&[&[0x01, 0x03][..], &BLOCK].concat()).to_le_bytes();
    let mut expected = vec![FLAG, 0x01, 0x03, 0x30, 0x00, 0x06, 0x80, ESCAPE, 0x5e, ESCAPE, 0x5d];
    for byte in fcs {
        if byte == FLAG || byte == ESCAPE {
            expected.extend_from_slice(&[ESCAPE, byte ^ 0x20]);
        } else {
            expected.push(byte);
        }
    }
    expected.push(FLAG);
    assert_eq!(frame, expected);
    assert_eq!(
        encode_frame(&BLOCK, &mut [0u8; 8]),
        Err(Error::BufferTooSmall {
            needed: frame.len(),
            available: 8
        })
    );
}

#[test]
fn frames_split_across_every_chunk_boundary() {
    let mut stream = vec![0xaa, 0x55]; // line noise before the first flag
    stream.extend(encoded(&BLOCK));
    stream.extend(encoded(&[0x22, 0x00, 0x03]));
    for chunk_len in 1..stream.len() {
        let mut deframer = HdlcDeframer::<64>::new();
        let frames: Vec<Vec<u8>> = stream
            .chunks(chunk_len)
            .flat_map(|chunk| frames_of(&mut deframer, chunk))
            .collect();
        assert_eq!(
            frames,
            [BLOCK.to_vec(), vec![0x22, 0x00, 0x03]],
            "chunks of {chunk_len}"
        );
        assert_eq!(
            deframer.stats(),
            DeframerStats {
                frames: 2,
                discarded_bytes: 2,
                ..Default::default()
            }
        );
    }
}

#[test]
fn bad_fcs_overrun_abort_and_runt_are_counted_and_skipped() {
    let good = encoded(&BLOCK);
    let mut corrupted = good.clone();
    corrupted[4] ^= 0x01;
    let long = encoded(&[0x30; 40]);
    let mut aborted = good[..5].to_vec();
    aborted.extend_from_slice(&[ESCAPE, FLAG]);
    let runt = [FLAG, 0x01, 0x03, 0x00, FLAG];
    let wrong_address = {
        // A frame with a good FCS but address 0x02.
        let mut body = vec![0x02, 0x03];
        body.extend_from_slice(&[0x30, 0x00, 0x03]);
        let fcs = crc16_x25(&body).to_le_bytes();
        let mut frame = vec![FLAG];
        frame.extend(body);
        frame.extend(fcs.iter().flat_map(|&b| {
            if b == FLAG || b == ESCAPE {
                vec![ESCAPE, b ^ 0x20]
            } else {
                vec![b]
            }
        }));
        frame.push(FLAG);
        frame
    };
    let stream: Vec<u8> = [corrupted, long, aborted, runt.to_vec(), wrong_address, good].concat();
    let mut deframer = HdlcDeframer::<32>::new();
    assert_eq!(frames_of(&mut deframer, &stream), [BLOCK.to_vec()]);
    let stats = deframer.stats();
    assert_eq!(
        (stats.frames, stats.fcs_errors, stats.overruns, stats.malformed),
        (1, 1, 1, 3)
    );
}

#[test]
fn shared_flags_and_idle_flags_are_not_errors() {
    let first = encoded(&BLOCK);
    let second = encoded(&[0x22, 0x00, 0x03]);
    // Back-to-back frames may share one flag; idle lines repeat flags.
    let stream = [&[FLAG, FLAG][..], &first[..first.len() - 1], &second, &[FLAG, FLAG]].concat();
    let mut deframer = HdlcDeframer::<64>::new();
    assert_eq!(frames_of(&mut deframer, &stream).len(), 2);
    assert_eq!(
        deframer.stats(),
        DeframerStats {
            frames: 2,
            ..Default::default()
        }
    );
}
