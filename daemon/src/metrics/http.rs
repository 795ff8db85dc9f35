//! The endpoint's HTTP side: one connection at a time, a bounded request, an answer, and the connection closed.

use std::io::{Read, Write};
use std::net::{Shutdown, TcpListener, TcpStream};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Mutex, PoisonError};
use std::time::{Duration, Instant, SystemTime};

use super::{render, Snapshot, CONTENT_TYPE};

/// The largest request read (a scrape's is a few hundred bytes).
pub const MAX_REQUEST_BYTES: usize = 8192;
/// The most headers a request may have.
const MAX_HEADERS: usize = 64;
/// How long one connection may take to send its request.
pub const REQUEST_DEADLINE: Duration = Duration::from_secs(2);
/// How long the rest of a refused request is read and dropped after the answer, so that closing does not reset
/// the connection before the client has read the answer.
const DRAIN_DEADLINE: Duration = Duration::from_secs(1);
/// How often the HTTP thread looks at its stop flag when no client connects.
const POLL_INTERVAL: Duration = Duration::from_millis(100);

pub(super) fn accept(listener: &TcpListener, snapshot: &Mutex<Snapshot>, stop: &AtomicBool) {
    while !stop.load(Ordering::Relaxed) {
        match listener.accept() {
            Ok((stream, peer)) => {
                if let Err(error) = answer(stream, snapshot) {
                    tracing::debug!(%peer, "metrics endpoint: {error}");
                }
            }
            Err(error) if error.kind() == std::io::ErrorKind::WouldBlock => std::thread::sleep(POLL_INTERVAL),
            Err(error) => {
                // Out of file descriptors and the like: wait rather than spin.
                tracing::warn!("metrics endpoint: {error}");
                std::thread::sleep(POLL_INTERVAL);
            }
        }
    }
}

/// An HTTP answer: status code, reason, content type, body.
struct Answer {
    status: u16,
    reason: &'static str,
    content_type: &'static str,
    body: String,
    /// `HEAD`: the headers without the body.
    head_only: bool,
}

impl Answer {
    fn error(status: u16, reason: &'static str, body: &str) -> Answer {
        Answer {
            status,
            reason,
            content_type: "text/plain; charset=utf-8",
            body: format!("{body}\n"),
            head_only: false,
        }
    }
}

/// Reads one request from `stream` (bounded in bytes and time), answers it and closes.
fn answer(mut stream: TcpStream, snapshot: &Mutex<Snapshot>) -> std::io::Result<()> {
    stream.set_nonblocking(false)?;
    stream.set_write_timeout(Some(REQUEST_DEADLINE))?;
    let deadline = Instant::now() + REQUEST_DEADLINE;
    let mut buffer = vec![0u8; MAX_REQUEST_BYTES];
    let mut filled = 0;
    let answer = loop {
        if filled == buffer.len() {
            break Answer::error(431, "Request Header Fields Too Large", "request too large");
        }
        let left = deadline.saturating_duration_since(Instant::now());
        if left.is_zero() {
            break Answer::error(408, "Request Timeout", "request not received in time");
        }
        stream.set_read_timeout(Some(left))?;
        match stream.read(&mut buffer[filled..]) {
            // The client left before sending a whole request: nobody to answer.
            Ok(0) => return Ok(()),
            Ok(read) => filled += read,
            Err(error)
                if matches!(
                    error.kind(),
                    std::io::ErrorKind::WouldBlock | std::io::ErrorKind::TimedOut
                ) =>
            {
                break Answer::error(408, "Request Timeout", "request not received in time");
            }
            Err(error) => return Err(error),
        }
        let mut headers = [httparse::EMPTY_HEADER; MAX_HEADERS];
        let mut request = httparse::Request::new(&mut headers);
        match request.parse(&buffer[..filled]) {
            Ok(httparse::Status::Complete(_)) => break route(request.method, request.path, snapshot),
            Ok(httparse::Status::Partial) => {}
            Err(httparse::Error::TooManyHeaders) => {
                break Answer::error(431, "Request Header Fields Too Large", "too many header fields");
            }
            Err(error) => break Answer::error(400, "Bad Request", &format!("not an HTTP request: {error}")),
        }
    };
    let body = if answer.head_only { "" } else { answer.body.as_str() };
    let head = format!(
        "HTTP/1.1 {} {}\r\nContent-Type: {}\r\nContent-Length: {}\r\nConnection: close\r\n\r\n",
        answer.status,
        answer.reason,
        answer.content_type,
        answer.body.len()
    );
    stream.write_all(head.as_bytes())?;
    stream.write_all(body.as_bytes())?;
    stream.flush()?;
    stream.shutdown(Shutdown::Write)?;
    if answer.status != 200 {
        drain(&mut stream, &mut buffer);
    }
    Ok(())
}

/// Reads and drops what the client still sends, for at most [`DRAIN_DEADLINE`]: closing a socket with unread
/// bytes resets the connection, and the client might lose the answer.
fn drain(stream: &mut TcpStream, buffer: &mut [u8]) {
    let deadline = Instant::now() + DRAIN_DEADLINE;
    loop {
        let left = deadline.saturating_duration_since(Instant::now());
        if left.is_zero() || stream.set_read_timeout(Some(left)).is_err() {
            return;
        }
        match stream.read(buffer) {
            Ok(0) | Err(_) => return,
            Ok(_) => {}
        }
    }
}

/// The answer to a complete request.
fn route(method: Option<&str>, path: Option<&str>, snapshot: &Mutex<Snapshot>) -> Answer {
    let path = path.unwrap_or_default().split('?').next().unwrap_or_default();
    match (method, path) {
        (Some(method @ ("GET" | "HEAD")), "/metrics") => Answer {
            status: 200,
            reason: "OK",
            content_type: CONTENT_TYPE,
            body: render(
                &snapshot.lock().unwrap_or_else(PoisonError::into_inner),
                SystemTime::now(),
            ),
            head_only: method == "HEAD",
        },
        (Some("GET" | "HEAD"), _) => Answer::error(404, "Not Found", "not found: the metrics are at /metrics"),
        _ => Answer::error(405, "Method Not Allowed", "method not allowed: GET /metrics"),
    }
}
