//! Where `azbias simulate` sends its packets, and when: the recording, UDP and serial outputs, paced by plot time.

use super::*;

/// Paces packets by plot time: packet at plot time `t` goes out at `start + (t - t0) / speed`.
pub(super) struct Pacer {
    speed: Option<f64>,
    origin: Option<(f64, Instant)>,
}

impl Pacer {
    pub(super) fn new(speed: Option<f64>) -> Self {
        Pacer { speed, origin: None }
    }

    pub(super) fn wait_for(&mut self, time_s: f64) {
        let Some(speed) = self.speed else { return };
        let (t0, start) = *self.origin.get_or_insert((time_s, Instant::now()));
        let due = start + Duration::from_secs_f64(((time_s - t0) / speed).max(0.0));
        let now = Instant::now();
        if due > now {
            std::thread::sleep(due - now);
        }
    }
}

/// Every output the arguments asked for.
pub(super) struct Outputs {
    recording: Option<RecordingWriter>,
    udp: Option<(UdpSocket, SocketAddr)>,
    serial: Option<(PathBuf, Box<dyn serialport::SerialPort>, Framing)>,
    frame: Vec<u8>,
}

impl Outputs {
    pub(super) fn open(args: &SimulateArgs) -> Result<Self, String> {
        let recording = match &args.recording {
            None => None,
            Some(path) => {
                let format = args.recording_format.unwrap_or_else(|| WriteFormat::of_path(path));
                Some(RecordingWriter::create(path, format)?)
            }
        };
        let udp = match args.udp {
            None => None,
            Some(destination) => {
                let local: SocketAddr = if destination.is_ipv4() {
                    ([0, 0, 0, 0], 0).into()
                } else {
                    ([0u16; 8], 0).into()
                };
                let socket = UdpSocket::bind(local).map_err(|e| format!("udp: {e}"))?;
                if destination.ip().is_multicast() {
                    let setup = if destination.is_ipv4() {
                        socket.set_multicast_ttl_v4(1).and(socket.set_multicast_loop_v4(true))
                    } else {
                        socket.set_multicast_loop_v6(true)
                    };
                    setup.map_err(|e| format!("udp multicast: {e}"))?;
                }
                Some((socket, destination))
            }
        };
        let serial = match &args.serial {
            None => None,
            Some(path) => {
                let port = serialport::new(path.to_string_lossy(), args.baud)
                    .timeout(Duration::from_secs(5))
                    .open()
                    .map_err(|e| format!("{}: {e}", path.display()))?;
                Some((path.clone(), port, args.framing))
            }
        };
        Ok(Outputs {
            recording,
            udp,
            serial,
            frame: Vec::new(),
        })
    }

    pub(super) fn write(&mut self, packet: &Packet<'_>) -> Result<(), String> {
        if let Some(recording) = &mut self.recording {
            recording.write(packet.time_s, packet.blocks)?;
        }
        if let Some((socket, destination)) = &self.udp {
            socket
                .send_to(packet.blocks, *destination)
                .map_err(|e| format!("udp {destination}: {e}"))?;
        }
        if let Some((path, port, framing)) = &mut self.serial {
            let bytes = match framing {
                Framing::Raw => packet.blocks,
                Framing::Hdlc => {
                    self.frame.resize(hdlc::max_encoded_len(packet.blocks.len()), 0);
                    let len = hdlc::encode_frame(packet.blocks, &mut self.frame).map_err(|e| format!("hdlc: {e}"))?;
                    &self.frame[..len]
                }
            };
            port.write_all(bytes).map_err(|e| format!("{}: {e}", path.display()))?;
        }
        Ok(())
    }

    pub(super) fn finish(self) -> Result<(), String> {
        if let Some(recording) = self.recording {
            recording.finish()?;
        }
        if let Some((path, mut port, _)) = self.serial {
            port.flush().map_err(|e| format!("{}: {e}", path.display()))?;
        }
        Ok(())
    }
}
