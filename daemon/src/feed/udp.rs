//! UDP feeds: unicast, or multicast joined on an interface. Each datagram (one or more ASTERIX data blocks) is one
//! payload for the station.
//!
//! The socket is made with `socket2` so that it can set `SO_REUSEADDR` before binding (several programs on one
//! host, e.g. azbias beside a recorder, can then listen to the same multicast group and port), ask for a large
//! receive buffer (radar bursts at the antenna's north crossing), and join a group on a chosen interface.

use std::io;
use std::net::{IpAddr, Ipv4Addr, SocketAddr, UdpSocket};
use std::thread::JoinHandle;

use socket2::{Domain, Protocol, Socket, Type};

use super::{Sink, POLL_INTERVAL};

/// Receive buffer asked of the kernel (it may grant less, see `net.core.rmem_max`).
pub const RECEIVE_BUFFER_BYTES: usize = 4 << 20;
/// The largest UDP payload (IPv4: 65 535 - 8 - 20).
const MAX_DATAGRAM: usize = 65_507;

/// Opens and binds the socket, and joins `group` if given. `interface` names the interface (`eth0`) or gives an
/// IPv4 address of it; IPv6 groups need a name (or none, for the system's choice).
pub fn open(bind: SocketAddr, group: Option<IpAddr>, interface: Option<&str>) -> io::Result<UdpSocket> {
    let socket = Socket::new(Domain::for_address(bind), Type::DGRAM, Some(Protocol::UDP))?;
    socket.set_reuse_address(true)?;
    if let Err(e) = socket.set_recv_buffer_size(RECEIVE_BUFFER_BYTES) {
        tracing::warn!(%bind, "cannot enlarge the receive buffer: {e}");
    }
    socket.bind(&bind.into())?;
    match group {
        None => {}
        Some(IpAddr::V4(group)) => {
            if !group.is_multicast() {
                return Err(io::Error::new(
                    io::ErrorKind::InvalidInput,
                    format!("{group} is not a multicast group"),
                ));
            }
            let interface = match interface {
                None => Ipv4Addr::UNSPECIFIED,
                Some(text) => match text.parse::<Ipv4Addr>() {
                    Ok(address) => address,
                    Err(_) => {
                        let index = interface_index(text)?;
                        socket.join_multicast_v4_n(&group, &socket2::InterfaceIndexOrAddress::Index(index))?;
                        return Ok(socket.into());
                    }
                },
            };
            socket.join_multicast_v4(&group, &interface)?;
        }
        Some(IpAddr::V6(group)) => {
            if !group.is_multicast() {
                return Err(io::Error::new(
                    io::ErrorKind::InvalidInput,
                    format!("{group} is not a multicast group"),
                ));
            }
            let index = interface.map(interface_index).transpose()?.unwrap_or(0);
            socket.join_multicast_v6(&group, index)?;
        }
    }
    Ok(socket.into())
}

/// The index of a network interface by name, from sysfs (Linux); no `unsafe` call to `if_nametoindex` needed.
fn interface_index(name: &str) -> io::Result<u32> {
    if name.is_empty() || name.contains('/') || name.starts_with('.') {
        return Err(io::Error::new(
            io::ErrorKind::InvalidInput,
            format!("bad interface name {name:?}"),
        ));
    }
    let path = format!("/sys/class/net/{name}/ifindex");
    let text = std::fs::read_to_string(&path)
        .map_err(|e| io::Error::new(e.kind(), format!("interface {name:?} ({path}): {e}")))?;
    text.trim()
        .parse()
        .map_err(|_| io::Error::new(io::ErrorKind::InvalidData, format!("{path}: not an index: {text:?}")))
}

/// Receives datagrams on its own thread until the stop flag is set or the station goes away.
pub(crate) fn spawn(socket: UdpSocket, sink: Sink) -> io::Result<JoinHandle<()>> {
    socket.set_read_timeout(Some(POLL_INTERVAL))?;
    std::thread::Builder::new()
        .name(format!("feed-{}", sink.feed))
        .spawn(move || receive(&socket, &sink))
}

fn receive(socket: &UdpSocket, sink: &Sink) {
    let mut buffer = vec![0u8; MAX_DATAGRAM + 1];
    while !sink.stopped() {
        match socket.recv_from(&mut buffer) {
            Ok((len, _peer)) => {
                if !sink.deliver(&buffer[..len]) {
                    return;
                }
            }
            Err(e) if matches!(e.kind(), io::ErrorKind::WouldBlock | io::ErrorKind::TimedOut) => {}
            // ICMP port-unreachable echoes and the like: counted, and the socket goes on.
            Err(e) => {
                let errors = sink
                    .counters
                    .read_errors
                    .fetch_add(1, std::sync::atomic::Ordering::Relaxed)
                    + 1;
                if errors == 1 || errors % 1000 == 0 {
                    tracing::warn!(feed = %sink.name, errors, "receive error: {e}");
                }
                std::thread::sleep(POLL_INTERVAL / 10);
            }
        }
    }
}
