//! Property tests: typed CAT048 and CAT034 records survive emit then parse; any bytes decode to values or
//! errors, never a panic; deframers deliver what the encoder framed, however the stream is chunked.

use azbias_asterix::framing::hdlc::{encode_frame, max_encoded_len, HdlcDeframer};
use azbias_asterix::framing::raw::RawDeframer;
use azbias_asterix::framing::Feed;
use azbias_asterix::item::Extended;
use azbias_asterix::{
    blocks, cat034, cat048, AircraftAddress, BlockWriter, Callsign, CartesianPosition, DataSource, FlightLevel,
    OctalCode, PolarPosition, PolarVelocity, Record, TimeOfDay,
};
use proptest::prelude::*;

fn octal_code() -> impl Strategy<Value = OctalCode> {
    (0u16..0o10000, any::<bool>(), any::<bool>(), any::<bool>()).prop_map(|(code, v, g, l)| OctalCode {
        code,
        not_validated: v,
        garbled: g,
        not_from_reply: l,
    })
}

fn extended<const N: usize>() -> impl Strategy<Value = Extended<N>> {
    proptest::collection::vec(any::<u8>(), 1..=N).prop_map(|octets| Extended::new(&octets).unwrap())
}

fn callsign() -> impl Strategy<Value = Callsign> {
    "[A-Z0-9 ]{0,8}".prop_map(|text| Callsign::new(&text).unwrap())
}

prop_compose! {
    fn cat048_repr()(
        source in proptest::option::of(any::<(u8, u8)>()),
        time in proptest::option::of(0u32..(1 << 24)),
        descriptor in proptest::option::of(extended::<6>()),
        position in proptest::option::of(any::<(u16, u16)>()),
        mode3a in proptest::option::of(octal_code()),
        level in proptest::option::of((-8192i16..8192, any::<bool>(), any::<bool>())),
        address in proptest::option::of(0u32..(1 << 24)),
        identification in proptest::option::of(callsign()),
        track in proptest::option::of(0u16..4096),
        cartesian in proptest::option::of(any::<(i16, i16)>()),
        velocity in proptest::option::of(any::<(u16, u16)>()),
        status in proptest::option::of(extended::<2>()),
        height in proptest::option::of(-8192i16..8192),
        characteristics in proptest::option::of(proptest::array::uniform7(proptest::option::of(any::<u8>()))),
        special in proptest::option::of(proptest::collection::vec(any::<u8>(), 0..8)),
    ) -> (cat048::Repr<'static>, Option<Vec<u8>>) {
        let special_item = special.map(|content| [&[content.len() as u8 + 1][..], &content].concat());
        let repr = cat048::Repr {
            data_source: source.map(|(sac, sic)| DataSource { sac, sic }),
            time_of_day: time.map(|raw| TimeOfDay { raw }),
            target_descriptor: descriptor.map(cat048::TargetDescriptor),
            measured_position: position.map(|(rho, theta)| PolarPosition { rho, theta }),
            mode3a,
            flight_level: level.map(|(quarters, v, g)| FlightLevel { quarters, not_validated: v, garbled: g }),
            aircraft_address: address.map(AircraftAddress),
            aircraft_identification: identification,
            track_number: track.map(cat048::TrackNumber),
            calculated_position: cartesian.map(|(x, y)| CartesianPosition { x, y }),
            velocity: velocity.map(|(ground_speed, heading)| PolarVelocity { ground_speed, heading }),
            track_status: status.map(cat048::TrackStatus),
            measured_height: height.map(|raw| cat048::MeasuredHeight { raw }),
            plot_characteristics: characteristics.filter(|c| c.iter().any(Option::is_some)).map(|c| {
                cat048::PlotCharacteristics {
                    ssr_runlength: c[0],
                    ssr_replies: c[1],
                    ssr_amplitude_dbm: c[2].map(|v| v as i8),
                    psr_runlength: c[3],
                    psr_amplitude_dbm: c[4].map(|v| v as i8),
                    range_difference: c[5].map(|v| v as i8),
                    azimuth_difference: c[6].map(|v| v as i8),
                }
            }),
            ..Default::default()
        };
        (repr, special_item)
    }
}

fn chunked(stream: &[u8], cuts: &[usize]) -> Vec<Vec<u8>> {
    let mut chunks = Vec::new();
    let mut rest = stream;
    for &cut in cuts {
        let (chunk, tail) = rest.split_at(cut.min(rest.len()));
        chunks.push(chunk.to_vec());
        rest = tail;
    }
    chunks.push(rest.to_vec());
    chunks
}

proptest! {
    #[test]
    fn cat048_emit_then_parse_is_identity((repr, special) in cat048_repr()) {
        let mut repr = repr;
        repr.special_purpose = special.as_deref();
        // A record needs at least one item.
        prop_assume!(repr != cat048::Repr::default());
        let mut buf = [0u8; 256];
        let len = repr.emit(&mut buf).unwrap();
        prop_assert_eq!(len, repr.buffer_len());
        let record = cat048::Record::new_checked(&buf[..len]).unwrap();
        prop_assert_eq!(record.len(), len);
        prop_assert_eq!(cat048::Repr::parse(&record), repr);
    }

    #[test]
    fn cat034_emit_then_parse_is_identity(
        source in proptest::option::of(any::<(u8, u8)>()),
        kind in proptest::option::of(1u8..8),
        time in proptest::option::of(0u32..(1 << 24)),
        sector in proptest::option::of(any::<u8>()),
        status in proptest::option::of((any::<Option<u8>>(), any::<Option<u8>>(), any::<Option<u8>>(), any::<Option<[u8; 2]>>())),
        mode in proptest::option::of((any::<Option<u8>>(), any::<Option<u8>>(), any::<Option<u8>>(), any::<Option<u8>>())),
        position in proptest::option::of((any::<i16>(), -(1i32 << 23)..(1 << 23), -(1i32 << 23)..(1 << 23))),
    ) {
        let repr = cat034::Repr {
            data_source: source.map(|(sac, sic)| DataSource { sac, sic }),
            message_type: kind.map(cat034::MessageType),
            time_of_day: time.map(|raw| TimeOfDay { raw }),
            sector: sector.map(azbias_asterix::item::Sector),
            system_status: status.map(|(common, psr, ssr, mode_s)| cat034::SystemStatus { common, psr, ssr, mode_s }),
            processing_mode: mode.map(|(common, psr, ssr, mode_s)| cat034::ProcessingMode { common, psr, ssr, mode_s }),
            source_position: position.map(|(height_m, latitude, longitude)| cat034::SourcePosition { height_m, latitude, longitude }),
            ..Default::default()
        };
        prop_assume!(repr != cat034::Repr::default());
        let mut buf = [0u8; 64];
        let len = repr.emit(&mut buf).unwrap();
        let record = cat034::Record::new_checked(&buf[..len]).unwrap();
        prop_assert_eq!(cat034::Repr::parse(&record), repr);
    }

    #[test]
    fn any_bytes_decode_without_panicking(bytes in proptest::collection::vec(any::<u8>(), 0..200)) {
        for block in blocks(&bytes) {
            let Ok(block) = block else { break };
            for record in block.records() {
                match record {
                    Ok(Record::Cat048(record)) => {
                        // Spare bits are not kept, so the bytes may differ; the values may not.
                        let repr = cat048::Repr::parse(&record);
                        let mut buf = vec![0u8; repr.buffer_len()];
                        let len = repr.emit(&mut buf).unwrap();
                        let again = cat048::Record::new_checked(&buf[..len]).unwrap();
                        prop_assert_eq!(cat048::Repr::parse(&again), repr);
                    }
                    Ok(other) => { let _ = other.raw().items().count(); }
                    Err(_) => {}
                }
            }
        }
    }

    #[test]
    fn polar_position_converts_back_to_the_same_lsbs(rho in any::<u16>(), theta in any::<u16>()) {
        let position = PolarPosition::<8> { rho, theta };
        prop_assert_eq!(PolarPosition::<8>::from_range_azimuth(position.range_nm(), position.azimuth_deg()), Ok(position));
    }

    #[test]
    fn deframers_deliver_every_block_in_any_chunking(
        reprs in proptest::collection::vec(cat048_repr(), 1..6),
        cuts in proptest::collection::vec(0usize..40, 0..10),
    ) {
        let mut stream_raw = Vec::new();
        let mut stream_hdlc = Vec::new();
        let mut expected = Vec::new();
        for (repr, _) in reprs.iter().filter(|(repr, _)| *repr != cat048::Repr::default()) {
            let mut buf = [0u8; 512];
            let mut writer = BlockWriter::new(&mut buf, cat048::CATEGORY).unwrap();
            writer.push(repr).unwrap();
            let block = writer.finish().to_vec();
            let mut frame = vec![0u8; max_encoded_len(block.len())];
            let len = encode_frame(&block, &mut frame).unwrap();
            stream_hdlc.extend_from_slice(&frame[..len]);
            stream_raw.extend_from_slice(&block);
            expected.push(block);
        }
        let mut hdlc = HdlcDeframer::<512>::new();
        let mut raw = RawDeframer::<512>::new();
        let (mut from_hdlc, mut from_raw) = (Vec::new(), Vec::new());
        for chunk in chunked(&stream_hdlc, &cuts) {
            let mut window = &chunk[..];
            while let Feed::Frame { payload, remaining } = hdlc.feed(window) {
                from_hdlc.push(payload.to_vec());
                window = remaining;
            }
        }
        for chunk in chunked(&stream_raw, &cuts) {
            let mut window = &chunk[..];
            while let Feed::Frame { payload, remaining } = raw.feed(window) {
                from_raw.push(payload.to_vec());
                window = remaining;
            }
        }
        prop_assert_eq!(&from_hdlc, &expected);
        prop_assert_eq!(&from_raw, &expected);
    }
}
