//! Serial feeds: a port read in whatever chunks the driver returns, deframed by the core's HDLC or raw-stream
//! deframer, one payload per frame.
//!
//! A port that cannot be opened, or that fails while read (a USB adapter pulled out, a pseudo-terminal whose other
//! side closed), is a warning, not an exit: the thread closes it and opens it again with exponential back-off from
//! [`BACKOFF_START`] to [`BACKOFF_MAX`], for as long as the daemon runs. The deframer starts afresh on each opening
//! (a frame cut by the loss is dropped); its counters add up over all openings in the feed's counters.

use std::io;
use std::path::PathBuf;
use std::thread::JoinHandle;
use std::time::Duration;

use azbias_core::framing::hdlc::HdlcDeframer;
use azbias_core::framing::raw::RawDeframer;
use azbias_core::framing::{DeframerStats, Feed};
use serialport::SerialPort;

use super::{add, Framing, Sink, POLL_INTERVAL};

/// First wait before reopening a lost port.
pub const BACKOFF_START: Duration = Duration::from_millis(200);
/// Longest wait between attempts to reopen.
pub const BACKOFF_MAX: Duration = Duration::from_secs(5);
/// Deframer buffer: the longest ASTERIX data block (LEN is 16 bits) plus the HDLC address, control and FCS.
pub const FRAME_CAPACITY: usize = 65_535 + 4;
/// Bytes asked of one read.
const READ_CHUNK: usize = 4096;

/// Either deframer, behind one `feed`.
enum Deframer {
    Hdlc(Box<HdlcDeframer<FRAME_CAPACITY>>),
    Raw(Box<RawDeframer<FRAME_CAPACITY>>),
}

impl Deframer {
    fn new(framing: Framing) -> Self {
        match framing {
            Framing::Hdlc => Deframer::Hdlc(Box::new(HdlcDeframer::new())),
            Framing::Raw => Deframer::Raw(Box::new(RawDeframer::new())),
        }
    }

    fn stats(&self) -> DeframerStats {
        match self {
            Deframer::Hdlc(deframer) => deframer.stats(),
            Deframer::Raw(deframer) => deframer.stats(),
        }
    }

    /// Feeds a chunk and delivers every frame it completes; false once the station has gone.
    fn feed_all(&mut self, chunk: &[u8], sink: &Sink) -> bool {
        let mut window = chunk;
        loop {
            let fed = match self {
                Deframer::Hdlc(deframer) => deframer.feed(window),
                Deframer::Raw(deframer) => deframer.feed(window),
            };
            match fed {
                Feed::Consumed => return true,
                Feed::Frame { payload, remaining } => {
                    if !sink.deliver(payload) {
                        return false;
                    }
                    window = remaining;
                }
            }
        }
    }
}

/// Adds what the deframer counted since `seen` to the feed's counters.
fn account(sink: &Sink, now: DeframerStats, seen: &mut DeframerStats) {
    let counters = &sink.counters;
    add(&counters.fcs_errors, now.fcs_errors - seen.fcs_errors);
    add(&counters.malformed_frames, now.malformed - seen.malformed);
    add(&counters.overruns, now.overruns - seen.overruns);
    add(&counters.discarded_bytes, now.discarded_bytes - seen.discarded_bytes);
    *seen = now;
}

pub(crate) fn spawn(path: PathBuf, baud: u32, framing: Framing, sink: Sink) -> io::Result<JoinHandle<()>> {
    std::thread::Builder::new()
        .name(format!("feed-{}", sink.feed))
        .spawn(move || run(&path, baud, framing, &sink))
}

fn open(path: &str, baud: u32) -> serialport::Result<Box<dyn SerialPort>> {
    serialport::new(path, baud).timeout(POLL_INTERVAL).open()
}

/// Sleeps `duration` in slices, returning early (false) if the feed is stopped.
fn wait(duration: Duration, sink: &Sink) -> bool {
    let slice = POLL_INTERVAL / 2;
    let mut left = duration;
    while !left.is_zero() {
        if sink.stopped() {
            return false;
        }
        let step = left.min(slice);
        std::thread::sleep(step);
        left -= step;
    }
    !sink.stopped()
}

fn run(path: &std::path::Path, baud: u32, framing: Framing, sink: &Sink) {
    let path_text = path.to_string_lossy().into_owned();
    let mut backoff = BACKOFF_START;
    let mut ever_opened = false;
    let mut failures_in_a_row = 0u64;
    while !sink.stopped() {
        let mut port = match open(&path_text, baud) {
            Ok(port) => port,
            Err(e) => {
                add(&sink.counters.open_failures, 1);
                failures_in_a_row += 1;
                // Warn on the first failure of a spell and then about once a minute at the longest back-off.
                if failures_in_a_row == 1 || failures_in_a_row % 12 == 0 {
                    tracing::warn!(feed = %sink.name, retry_in_ms = backoff.as_millis() as u64, "cannot open serial port: {e}");
                }
                if !wait(backoff, sink) {
                    return;
                }
                backoff = (backoff * 2).min(BACKOFF_MAX);
                continue;
            }
        };
        if ever_opened {
            add(&sink.counters.reopened, 1);
            tracing::info!(feed = %sink.name, "serial port open again");
        } else {
            tracing::info!(feed = %sink.name, "serial port open");
        }
        ever_opened = true;
        failures_in_a_row = 0;
        backoff = BACKOFF_START;
        match read_port(&mut *port, framing, sink) {
            Ok(()) => return,
            Err(e) => {
                add(&sink.counters.read_errors, 1);
                tracing::warn!(feed = %sink.name, retry_in_ms = backoff.as_millis() as u64, "serial port lost: {e}");
                drop(port);
                if !wait(backoff, sink) {
                    return;
                }
            }
        }
    }
}

/// Reads until the feed stops (`Ok`) or the port fails (`Err`).
fn read_port(port: &mut dyn SerialPort, framing: Framing, sink: &Sink) -> io::Result<()> {
    let mut deframer = Deframer::new(framing);
    let mut seen = DeframerStats::default();
    let mut chunk = [0u8; READ_CHUNK];
    while !sink.stopped() {
        match port.read(&mut chunk) {
            // A tty read of nothing after the port said it was readable: the line hung up.
            Ok(0) => return Err(io::Error::new(io::ErrorKind::UnexpectedEof, "hang-up (end of data)")),
            Ok(len) => {
                let delivering = deframer.feed_all(&chunk[..len], sink);
                account(sink, deframer.stats(), &mut seen);
                if !delivering {
                    return Ok(());
                }
            }
            Err(e)
                if matches!(
                    e.kind(),
                    io::ErrorKind::TimedOut | io::ErrorKind::WouldBlock | io::ErrorKind::Interrupted
                ) => {}
            Err(e) => return Err(e),
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use std::sync::atomic::AtomicBool;
    use std::sync::Arc;

    use super::*;
    use crate::feed::FeedCounters;

    fn sink(capacity: usize) -> (Sink, std::sync::mpsc::Receiver<crate::feed::Payload>) {
        let (queue, receiver) = std::sync::mpsc::sync_channel(capacity);
        let sink = Sink {
            feed: 0,
            name: "test".into(),
            queue,
            counters: Arc::new(FeedCounters::default()),
            stop: Arc::new(AtomicBool::new(false)),
        };
        (sink, receiver)
    }

    /// Frames split across chunks arrive whole; a corrupted one is counted; a full queue drops and counts.
    #[test]
    fn deframes_chunks_counts_errors_and_drops() {
        let block = [48u8, 0, 6, 0x80, 0, 1];
        let mut stream = Vec::new();
        let mut frame = [0u8; 64];
        for _ in 0..3 {
            let len = azbias_core::framing::hdlc::encode_frame(&block, &mut frame).unwrap();
            stream.extend_from_slice(&frame[..len]);
        }
        let len = azbias_core::framing::hdlc::encode_frame(&block, &mut frame).unwrap();
        frame[4] ^= 0x01;
        stream.extend_from_slice(&frame[..len]);

        let (sink, receiver) = sink(2);
        let mut deframer = Deframer::new(Framing::Hdlc);
        let mut seen = DeframerStats::default();
        for piece in stream.chunks(5) {
            assert!(deframer.feed_all(piece, &sink));
            account(&sink, deframer.stats(), &mut seen);
        }
        let stats = sink.counters.snapshot();
        assert_eq!((stats.payloads, stats.dropped_queue_full, stats.fcs_errors), (2, 1, 1));
        assert_eq!(receiver.try_recv().unwrap().bytes, block);
    }
}
