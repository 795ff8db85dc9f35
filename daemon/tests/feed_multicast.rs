//! The UDP feed joins multicast groups: inside a private network namespace (`unshare -n`, loopback up, a route
//! for 224.0.0.0/4 on it) the daemon's own feeds ([`Feeds::start`]) join one group on `lo` by name and another
//! by the interface's address; datagrams sent on loopback to each group reach the feed that joined it, and one
//! sent to a group nobody joined reaches no feed.
//!
//! A fresh namespace needs privilege (root, or unprivileged user namespaces). The test re-executes its own binary
//! under `unshare -n` and runs the check there; where the namespace cannot be made it is skipped, except under
//! `CI`, where it fails.

use std::net::{Ipv4Addr, SocketAddr, SocketAddrV4, UdpSocket};
use std::process::Command;
use std::sync::mpsc::RecvTimeoutError;
use std::time::Duration;

use azbias::feed::{FeedSpec, Feeds};

/// Set in the re-executed test: it runs inside the namespace.
const INSIDE_NAMESPACE: &str = "AZBIAS_TEST_IN_NETNS";
/// Makes the namespace usable for multicast on loopback; `"$@"` then runs what follows.
const SETUP: &str = "ip link set lo up && ip route add 224.0.0.0/4 dev lo";
const TEST_NAME: &str = "a_joined_group_reaches_the_feed_in_a_private_namespace";

const JOINED_BY_NAME: Ipv4Addr = Ipv4Addr::new(239, 255, 77, 1);
const JOINED_BY_ADDRESS: Ipv4Addr = Ipv4Addr::new(239, 255, 77, 2);
const NOT_JOINED: Ipv4Addr = Ipv4Addr::new(239, 255, 77, 3);
const ARRIVAL: Duration = Duration::from_secs(5);

#[test]
fn a_joined_group_reaches_the_feed_in_a_private_namespace() {
    if std::env::var_os(INSIDE_NAMESPACE).is_some() {
        joined_groups_arrive();
        return;
    }
    let probe = Command::new("unshare").args(["-n", "sh", "-c", SETUP]).output();
    let made = probe.as_ref().is_ok_and(|output| output.status.success());
    if !made {
        let why = match &probe {
            Ok(output) => String::from_utf8_lossy(&output.stderr).into_owned(),
            Err(e) => format!("unshare: {e}"),
        };
        assert!(
            std::env::var_os("CI").is_none(),
            "a private network namespace cannot be made (CI must allow it): {why}"
        );
        eprintln!("skipping: a private network namespace cannot be made: {why}");
        return;
    }
    let test_binary = std::env::current_exe().expect("the test binary's path");
    let output = Command::new("unshare")
        .args(["-n", "sh", "-c", &format!("{SETUP} && exec \"$@\""), "sh"])
        .arg(test_binary)
        .args([TEST_NAME, "--exact", "--nocapture", "--test-threads=1"])
        .env(INSIDE_NAMESPACE, "1")
        .output()
        .expect("unshare runs");
    let stdout = String::from_utf8_lossy(&output.stdout);
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(
        output.status.success() && stdout.contains("1 passed"),
        "the check inside the namespace failed ({}):\n{stdout}\n{stderr}",
        output.status
    );
}

/// Inside the namespace: two feeds joined, three groups sent to.
fn joined_groups_arrive() {
    let (port_by_name, port_by_address) = (free_port(), free_port());
    let any = |port| SocketAddr::V4(SocketAddrV4::new(Ipv4Addr::UNSPECIFIED, port));
    let specs = [
        FeedSpec::Udp {
            name: None,
            bind: any(port_by_name),
            group: Some(JOINED_BY_NAME.into()),
            interface: Some("lo".into()),
        },
        FeedSpec::Udp {
            name: None,
            bind: any(port_by_address),
            group: Some(JOINED_BY_ADDRESS.into()),
            interface: Some("127.0.0.1".into()),
        },
    ];
    let (mut feeds, payloads) = Feeds::start(&specs, 16).expect("the feeds join their groups");

    let sender = UdpSocket::bind("127.0.0.1:0").expect("sender");
    sender.set_multicast_loop_v4(true).expect("multicast loop");
    sender.set_multicast_ttl_v4(1).expect("multicast ttl");
    let send = |group: Ipv4Addr, port: u16, bytes: &[u8]| {
        sender
            .send_to(bytes, SocketAddrV4::new(group, port))
            .unwrap_or_else(|e| panic!("send to {group}:{port}: {e}"));
    };
    // First to a group on the first feed's port that no socket joined: it must not arrive.
    send(NOT_JOINED, port_by_name, b"not joined");
    send(JOINED_BY_NAME, port_by_name, b"joined on lo");
    send(JOINED_BY_ADDRESS, port_by_address, b"joined on 127.0.0.1");

    let mut arrived = Vec::new();
    for _ in 0..2 {
        match payloads.recv_timeout(ARRIVAL) {
            Ok(payload) => arrived.push((payload.feed, payload.bytes)),
            Err(e) => panic!("a datagram to a joined group did not arrive ({e:?}); arrived: {arrived:?}"),
        }
    }
    arrived.sort();
    assert_eq!(
        arrived,
        [(0, b"joined on lo".to_vec()), (1, b"joined on 127.0.0.1".to_vec())],
        "each group reaches the feed that joined it"
    );
    match payloads.recv_timeout(Duration::from_millis(500)) {
        Err(RecvTimeoutError::Timeout) => {}
        other => panic!("nothing else may arrive, got {other:?}"),
    }
    let counted: Vec<u64> = feeds.stats().iter().map(|(_, stats)| stats.payloads).collect();
    assert_eq!(counted, [1, 1], "each feed counts its one datagram");
    feeds.stop();
}

/// A UDP port nothing listens on (the namespace is fresh; the kernel picks one and it is let go).
fn free_port() -> u16 {
    UdpSocket::bind("0.0.0.0:0")
        .and_then(|socket| socket.local_addr())
        .expect("a free port")
        .port()
}
