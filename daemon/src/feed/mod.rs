//! Live feeds: UDP sockets and serial ports that deliver ASTERIX payloads to the station.
//!
//! Each feed runs on its own thread and hands whole payloads (a UDP datagram, or one deframed serial frame; one or
//! more ASTERIX data blocks) to the station's thread over one bounded channel shared by all feeds. A feed never
//! waits for the station: when the channel is full the payload is dropped and counted in that feed's
//! [`FeedCounters::dropped_queue_full`]. Live radar data cannot be paused, and a stalled consumer must not grow
//! memory; the counters say what was lost. Every feed thread polls a shared stop flag at least every
//! [`POLL_INTERVAL`], so shutdown takes at most that long.
//!
//! The data path: socket or port -> (serial: HDLC or raw deframer of the core) -> [`Payload`] -> channel ->
//! station.

pub mod serial;
pub mod udp;

use std::fmt;
use std::net::{IpAddr, SocketAddr};
use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::mpsc::{Receiver, SyncSender, TrySendError};
use std::sync::Arc;
use std::thread::JoinHandle;
use std::time::Duration;

use serde::{Deserialize, Serialize};

/// How often a blocked read returns to look at the stop flag.
pub const POLL_INTERVAL: Duration = Duration::from_millis(200);
/// Payloads waiting for the station, all feeds together. At a few hundred payloads per second per radar this is
/// several seconds of slack for a solve running on the station's thread.
pub const QUEUE_CAPACITY: usize = 4096;

/// Serial framing of a feed's byte stream (a serial `[[feed]]`'s `framing`, `azbias simulate --framing`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize, clap::ValueEnum)]
#[serde(rename_all = "lowercase")]
pub enum Framing {
    /// Asynchronous HDLC: 0x7E flags, 0x7D escapes, CRC-16/X.25 FCS; one or more data blocks per frame.
    #[default]
    Hdlc,
    /// Data blocks back to back, found by their CAT and LEN.
    Raw,
}

impl fmt::Display for Framing {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Framing::Hdlc => "hdlc",
            Framing::Raw => "raw",
        })
    }
}

/// What one feed listens to: a `[[feed]]` of the configuration, checked. `name` is the feed's in logs.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum FeedSpec {
    /// A UDP socket bound to `bind`; with `group`, it joins that multicast group on `interface` (a name such as
    /// `eth0`, or an IPv4 address of the interface; the system's choice when `None`).
    Udp {
        name: Option<String>,
        bind: SocketAddr,
        group: Option<IpAddr>,
        interface: Option<String>,
    },
    /// A serial port.
    Serial {
        name: Option<String>,
        path: PathBuf,
        baud: u32,
        framing: Framing,
    },
}

impl FeedSpec {
    /// How logs name the feed that is `index`th in the configuration: its number, its name if it has one, and what
    /// it listens to.
    fn label(&self, index: usize) -> String {
        let (FeedSpec::Udp { name, .. } | FeedSpec::Serial { name, .. }) = self;
        match name {
            Some(name) => format!("#{index} {name}: {self}"),
            None => format!("#{index} {self}"),
        }
    }
}

impl fmt::Display for FeedSpec {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            FeedSpec::Udp { bind, group: None, .. } => write!(f, "udp {bind}"),
            FeedSpec::Udp {
                bind,
                group: Some(group),
                interface,
                ..
            } => write!(
                f,
                "udp {bind} group {group}{}",
                interface.as_ref().map(|name| format!(" on {name}")).unwrap_or_default()
            ),
            FeedSpec::Serial {
                path, baud, framing, ..
            } => {
                write!(f, "serial {} {baud} baud {framing}", path.display())
            }
        }
    }
}

/// One payload from a feed: one or more ASTERIX data blocks, not yet checked.
#[derive(Debug)]
pub struct Payload {
    /// Index of the feed in the configuration's order.
    pub feed: usize,
    pub bytes: Vec<u8>,
}

/// A feed's counters, shared between its thread (writer) and the daemon (reader).
#[derive(Debug, Default)]
pub struct FeedCounters {
    /// Payloads handed to the station (datagrams, or deframed serial frames).
    pub payloads: AtomicU64,
    pub bytes: AtomicU64,
    /// Payloads dropped because the station's queue was full.
    pub dropped_queue_full: AtomicU64,
    /// Read errors that did not end the feed (UDP), or losses of the serial port.
    pub read_errors: AtomicU64,
    /// Serial: times the port was opened again after it was lost.
    pub reopened: AtomicU64,
    /// Serial: failed attempts to open the port.
    pub open_failures: AtomicU64,
    /// Serial deframer: frames dropped for a bad FCS.
    pub fcs_errors: AtomicU64,
    /// Serial deframer: frames dropped for their shape (too short, aborted, wrong address or control).
    pub malformed_frames: AtomicU64,
    /// Serial deframer: frames too long for its buffer.
    pub overruns: AtomicU64,
    /// Serial deframer: bytes skipped outside frames (before a flag, or raw-stream garbage).
    pub discarded_bytes: AtomicU64,
}

/// A snapshot of [`FeedCounters`] for logs and reports.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct FeedStats {
    pub payloads: u64,
    pub bytes: u64,
    pub dropped_queue_full: u64,
    pub read_errors: u64,
    pub reopened: u64,
    pub open_failures: u64,
    pub fcs_errors: u64,
    pub malformed_frames: u64,
    pub overruns: u64,
    pub discarded_bytes: u64,
}

impl FeedCounters {
    pub fn snapshot(&self) -> FeedStats {
        let get = |counter: &AtomicU64| counter.load(Ordering::Relaxed);
        FeedStats {
            payloads: get(&self.payloads),
            bytes: get(&self.bytes),
            dropped_queue_full: get(&self.dropped_queue_full),
            read_errors: get(&self.read_errors),
            reopened: get(&self.reopened),
            open_failures: get(&self.open_failures),
            fcs_errors: get(&self.fcs_errors),
            malformed_frames: get(&self.malformed_frames),
            overruns: get(&self.overruns),
            discarded_bytes: get(&self.discarded_bytes),
        }
    }
}

fn add(counter: &AtomicU64, value: u64) {
    counter.fetch_add(value, Ordering::Relaxed);
}

/// What a feed thread needs to deliver: its index, the queue, its counters and the stop flag.
#[derive(Debug, Clone)]
pub(crate) struct Sink {
    feed: usize,
    name: Arc<str>,
    queue: SyncSender<Payload>,
    counters: Arc<FeedCounters>,
    stop: Arc<AtomicBool>,
}

impl Sink {
    fn stopped(&self) -> bool {
        self.stop.load(Ordering::Relaxed)
    }

    /// Hands a payload to the station, or counts it dropped if the queue is full. Returns false once the
    /// station has gone (the receiver was dropped).
    fn deliver(&self, bytes: &[u8]) -> bool {
        let payload = Payload {
            feed: self.feed,
            bytes: bytes.to_vec(),
        };
        match self.queue.try_send(payload) {
            Ok(()) => {
                add(&self.counters.payloads, 1);
                add(&self.counters.bytes, bytes.len() as u64);
                true
            }
            Err(TrySendError::Full(_)) => {
                let dropped = self.counters.dropped_queue_full.fetch_add(1, Ordering::Relaxed) + 1;
                // A warning for the first drop and then for every 1000th: a stalled station must not flood the log.
                if dropped == 1 || dropped % 1000 == 0 {
                    tracing::warn!(feed = %self.name, dropped, "station queue full: payloads dropped");
                }
                true
            }
            Err(TrySendError::Disconnected(_)) => false,
        }
    }
}

/// The running feeds.
#[derive(Debug)]
pub struct Feeds {
    names: Vec<Arc<str>>,
    counters: Vec<Arc<FeedCounters>>,
    threads: Vec<JoinHandle<()>>,
    stop: Arc<AtomicBool>,
}

impl Feeds {
    /// Starts one thread per feed, all delivering into one queue of `capacity` payloads. A UDP socket that cannot
    /// be bound is an error here (the configuration is wrong); a serial port that cannot be opened is not (it is
    /// retried, see [`serial`]).
    pub fn start(specs: &[FeedSpec], capacity: usize) -> std::io::Result<(Feeds, Receiver<Payload>)> {
        let (queue, receiver) = std::sync::mpsc::sync_channel(capacity);
        let stop = Arc::new(AtomicBool::new(false));
        let mut feeds = Feeds {
            names: Vec::new(),
            counters: Vec::new(),
            threads: Vec::new(),
            stop: stop.clone(),
        };
        for (feed, spec) in specs.iter().enumerate() {
            let name: Arc<str> = spec.label(feed).into();
            let counters = Arc::new(FeedCounters::default());
            let sink = Sink {
                feed,
                name: name.clone(),
                queue: queue.clone(),
                counters: counters.clone(),
                stop: stop.clone(),
            };
            let spawned = match spec {
                FeedSpec::Udp {
                    bind, group, interface, ..
                } => udp::open(*bind, *group, interface.as_deref()).and_then(|socket| udp::spawn(socket, sink)),
                FeedSpec::Serial {
                    path, baud, framing, ..
                } => serial::spawn(path.clone(), *baud, *framing, sink),
            };
            match spawned {
                Ok(thread) => {
                    tracing::info!(feed = %name, "feed started");
                    feeds.names.push(name);
                    feeds.counters.push(counters);
                    feeds.threads.push(thread);
                }
                Err(e) => {
                    feeds.stop();
                    return Err(std::io::Error::new(e.kind(), format!("feed {name}: {e}")));
                }
            }
        }
        Ok((feeds, receiver))
    }

    pub fn is_empty(&self) -> bool {
        self.names.is_empty()
    }

    /// Each feed's name and counters, in configuration order.
    pub fn stats(&self) -> Vec<(Arc<str>, FeedStats)> {
        self.names
            .iter()
            .cloned()
            .zip(self.counters.iter().map(|counters| counters.snapshot()))
            .collect()
    }

    /// Asks every feed thread to finish and waits for them (at most about [`POLL_INTERVAL`]).
    pub fn stop(&mut self) {
        self.stop.store(true, Ordering::Relaxed);
        for thread in self.threads.drain(..) {
            if thread.join().is_err() {
                tracing::error!("a feed thread panicked");
            }
        }
    }
}

impl Drop for Feeds {
    fn drop(&mut self) {
        self.stop();
    }
}
