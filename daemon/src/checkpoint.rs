//! Checkpoints: the station's state (buffered plots, combined bias estimates, schedule, counters) saved so that a
//! restart goes on where it stopped.
//!
//! File layout (all integers little-endian):
//!
//! | bytes | field |
//! | --- | --- |
//! | 0..8 | magic `AZBIASCK` |
//! | 8..10 | format version, [`FORMAT_VERSION`] |
//! | 10..12 | reserved, zero |
//! | 12..20 | payload length in bytes |
//! | 20..24 | CRC-32 (IEEE) of the payload |
//! | 24.. | payload: postcard encoding of [`Body`] |
//!
//! A checkpoint is written to a temporary file beside the target, flushed to disk, and renamed over it, so a
//! crash leaves either the old checkpoint or the new one, never half of one. Reading checks magic, version, length
//! and checksum before decoding; any failure is a [`CheckpointError`] that the caller reports and then ignores
//! (the station starts empty: a damaged checkpoint costs one window of plots, never the daemon).

use std::fmt;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::time::{Duration, SystemTime};

use serde::{Deserialize, Serialize};

use crate::station::{Station, StationState};

pub const MAGIC: [u8; 8] = *b"AZBIASCK";
/// Bumped whenever [`Body`] or anything in it changes shape; older versions are refused, not misread.
pub const FORMAT_VERSION: u16 = 1;
const HEADER_LEN: usize = 24;

/// What a checkpoint holds.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Body {
    /// Wall-clock time of writing, ms since the Unix epoch.
    pub saved_unix_ms: u64,
    pub state: StationState,
}

/// Why a checkpoint could not be written or read.
#[derive(Debug)]
pub enum CheckpointError {
    Io {
        path: PathBuf,
        error: std::io::Error,
    },
    /// Not a checkpoint (wrong magic) or shorter than its header.
    NotACheckpoint {
        path: PathBuf,
    },
    UnsupportedVersion {
        path: PathBuf,
        version: u16,
    },
    /// The header says the payload is longer or shorter than what the file holds.
    WrongLength {
        path: PathBuf,
        declared: u64,
        actual: usize,
    },
    ChecksumMismatch {
        path: PathBuf,
        stored: u32,
        computed: u32,
    },
    Decode {
        path: PathBuf,
        error: postcard::Error,
    },
    Encode {
        error: postcard::Error,
    },
}

impl fmt::Display for CheckpointError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            CheckpointError::Io { path, error } => write!(f, "{}: {error}", path.display()),
            CheckpointError::NotACheckpoint { path } => write!(f, "{}: not an azbias checkpoint", path.display()),
            CheckpointError::UnsupportedVersion { path, version } => write!(
                f,
                "{}: checkpoint format version {version}, this azbias reads version {FORMAT_VERSION}",
                path.display()
            ),
            CheckpointError::WrongLength { path, declared, actual } => write!(
                f,
                "{}: damaged checkpoint: header says {declared} payload bytes, file has {actual}",
                path.display()
            ),
            CheckpointError::ChecksumMismatch { path, stored, computed } => write!(
                f,
                "{}: damaged checkpoint: CRC-32 {computed:08x}, header says {stored:08x}",
                path.display()
            ),
            CheckpointError::Decode { path, error } => write!(f, "{}: damaged checkpoint: {error}", path.display()),
            CheckpointError::Encode { error } => write!(f, "encoding the checkpoint: {error}"),
        }
    }
}

impl std::error::Error for CheckpointError {}

/// The checkpoint file's bytes for `body`.
pub fn encode(body: &Body) -> Result<Vec<u8>, CheckpointError> {
    let payload = postcard::to_stdvec(body).map_err(|error| CheckpointError::Encode { error })?;
    let mut bytes = Vec::with_capacity(HEADER_LEN + payload.len());
    bytes.extend_from_slice(&MAGIC);
    bytes.extend_from_slice(&FORMAT_VERSION.to_le_bytes());
    bytes.extend_from_slice(&[0, 0]);
    bytes.extend_from_slice(&(payload.len() as u64).to_le_bytes());
    bytes.extend_from_slice(&crc32fast::hash(&payload).to_le_bytes());
    bytes.extend_from_slice(&payload);
    Ok(bytes)
}

/// Checks and decodes a checkpoint file's bytes; `path` names it in errors.
pub fn decode(bytes: &[u8], path: &Path) -> Result<Body, CheckpointError> {
    let path = path.to_owned();
    if bytes.len() < HEADER_LEN || bytes[..8] != MAGIC {
        return Err(CheckpointError::NotACheckpoint { path });
    }
    let version = u16::from_le_bytes([bytes[8], bytes[9]]);
    if version != FORMAT_VERSION {
        return Err(CheckpointError::UnsupportedVersion { path, version });
    }
    let mut length = [0u8; 8];
    length.copy_from_slice(&bytes[12..20]);
    let declared = u64::from_le_bytes(length);
    let payload = &bytes[HEADER_LEN..];
    if declared != payload.len() as u64 {
        return Err(CheckpointError::WrongLength {
            path,
            declared,
            actual: payload.len(),
        });
    }
    let stored = u32::from_le_bytes([bytes[20], bytes[21], bytes[22], bytes[23]]);
    let computed = crc32fast::hash(payload);
    if stored != computed {
        return Err(CheckpointError::ChecksumMismatch { path, stored, computed });
    }
    postcard::from_bytes(payload).map_err(|error| CheckpointError::Decode { path, error })
}

/// Writes the station's state to `path` atomically (temporary file, flush, rename).
pub fn save(path: &Path, station: &Station, now: SystemTime) -> Result<(), CheckpointError> {
    let saved_unix_ms = now
        .duration_since(SystemTime::UNIX_EPOCH)
        .unwrap_or_default()
        .as_millis() as u64;
    let bytes = encode(&Body {
        saved_unix_ms,
        state: station.state(),
    })?;
    let io = |error| CheckpointError::Io {
        path: path.to_owned(),
        error,
    };
    let directory = path
        .parent()
        .filter(|p| !p.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    let file_name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_else(|| "checkpoint".into());
    let temporary = directory.join(format!(".{file_name}.tmp.{}", std::process::id()));
    let written = (|| {
        let mut file = std::fs::File::create(&temporary)?;
        file.write_all(&bytes)?;
        file.sync_all()?;
        std::fs::rename(&temporary, path)?;
        // Make the rename itself durable; not every file system lets a directory be opened, so best effort.
        if let Ok(dir) = std::fs::File::open(directory) {
            let _ = dir.sync_all();
        }
        Ok(())
    })();
    if written.is_err() {
        let _ = std::fs::remove_file(&temporary);
    }
    written.map_err(io)
}

/// Reads and checks a checkpoint.
pub fn load(path: &Path) -> Result<Body, CheckpointError> {
    let bytes = std::fs::read(path).map_err(|error| CheckpointError::Io {
        path: path.to_owned(),
        error,
    })?;
    decode(&bytes, path)
}

/// What [`restore`] did.
#[derive(Debug)]
// `Restored::Restored` reads as it should at the call sites (`azbias run` matches on it).
#[allow(clippy::enum_variant_names)]
pub enum Restored {
    /// No checkpoint file: the station starts empty.
    Missing,
    /// Restored; `plots` were buffered again (none if the checkpoint was older than a window).
    Restored { plots: usize, age: Duration },
    /// The file was there but unusable: report it; the station starts empty.
    Ignored(CheckpointError),
}

/// Restores a (fresh) station from the checkpoint at `path`, if there is a usable one.
pub fn restore(station: &mut Station, path: &Path, now: SystemTime) -> Restored {
    match load(path) {
        Ok(body) => {
            let saved = SystemTime::UNIX_EPOCH + Duration::from_millis(body.saved_unix_ms);
            let age = now.duration_since(saved).unwrap_or_default();
            station.restore(body.state, age.as_secs_f64());
            Restored::Restored {
                plots: station.buffered_plots(),
                age,
            }
        }
        Err(CheckpointError::Io { error, .. }) if error.kind() == std::io::ErrorKind::NotFound => Restored::Missing,
        Err(error) => Restored::Ignored(error),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::associate::PlotInput;
    use azbias_core::plot::Altitude;

    fn body() -> Body {
        let plot = PlotInput {
            radar: 1,
            time_s: 86_400.5,
            range_m: 120_000.0,
            azimuth_rad: 1.25,
            altitude: Some(Altitude::Pressure { metres: 9000.0 }),
            mode_s: Some(0xABCDEF),
            mode3a: None,
        };
        let mut state = StationState {
            plots: vec![plot; 3],
            radars: vec![(0, 1), (0, 2)],
            filters: vec![
                None,
                Some(crate::station::BiasFilter {
                    bias_rad: 0.004,
                    variance_rad2: 1e-9,
                    time_s: 86_000.0,
                }),
            ],
            filter_history: vec![
                vec![],
                vec![crate::station::BiasFilter {
                    bias_rad: 0.004,
                    variance_rad2: 1e-9,
                    time_s: 86_000.0,
                }],
            ],
            latest_s: Some(86_400.5),
            next_solve_s: Some(86_420.0),
            ..StationState::default()
        };
        state.counters.decode_error("truncated_block");
        Body {
            saved_unix_ms: 1_700_000_000_000,
            state,
        }
    }

    #[test]
    fn round_trip() {
        let bytes = encode(&body()).unwrap();
        assert_eq!(&bytes[..8], b"AZBIASCK");
        assert_eq!(decode(&bytes, Path::new("c")).unwrap(), body());
    }

    #[test]
    fn every_kind_of_damage_is_refused() {
        let path = Path::new("c");
        let bytes = encode(&body()).unwrap();
        for i in [HEADER_LEN, bytes.len() / 2, bytes.len() - 1] {
            let mut damaged = bytes.clone();
            damaged[i] ^= 1;
            assert!(
                matches!(decode(&damaged, path), Err(CheckpointError::ChecksumMismatch { .. })),
                "byte {i}"
            );
        }
        assert!(matches!(
            decode(&bytes[..bytes.len() - 1], path),
            Err(CheckpointError::WrongLength { .. })
        ));
        assert!(matches!(
            decode(&bytes[..10], path),
            Err(CheckpointError::NotACheckpoint { .. })
        ));
        let mut other_version = bytes.clone();
        other_version[8] = 99;
        assert!(matches!(
            decode(&other_version, path),
            Err(CheckpointError::UnsupportedVersion { version: 99, .. })
        ));
        // A payload that passes the checksum but is not a body.
        let mut nonsense = bytes[..HEADER_LEN].to_vec();
        nonsense.extend_from_slice(&[0xFF; 5]);
        nonsense[12..20].copy_from_slice(&5u64.to_le_bytes());
        nonsense[20..24].copy_from_slice(&crc32fast::hash(&[0xFF; 5]).to_le_bytes());
        assert!(matches!(decode(&nonsense, path), Err(CheckpointError::Decode { .. })));
    }

    #[test]
    fn save_is_atomic_and_restore_reports_damage() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("state.bin");
        let config = crate::config::Config::parse(
            "[[radar]]\nname='a'\nsac=0\nsic=1\nlatitude_deg=56\nlongitude_deg=60\nheight_m=0\n\
             [[radar]]\nname='b'\nsac=0\nsic=2\nlatitude_deg=57\nlongitude_deg=60\nheight_m=0\n",
            Path::new("t.toml"),
        )
        .unwrap()
        .station;
        let mut station = Station::new(config.clone());
        station.restore(body().state, 0.0);
        let now = SystemTime::UNIX_EPOCH + Duration::from_millis(1_700_000_000_000);
        save(&path, &station, now).unwrap();
        // Only the checkpoint itself is left in the directory: the temporary file was renamed.
        let names: Vec<_> = std::fs::read_dir(dir.path())
            .unwrap()
            .map(|e| e.unwrap().file_name())
            .collect();
        assert_eq!(names, vec![std::ffi::OsString::from("state.bin")]);

        let mut fresh = Station::new(config.clone());
        match restore(&mut fresh, &path, now + Duration::from_secs(10)) {
            Restored::Restored { plots, age } => assert_eq!((plots, age.as_secs()), (3, 10)),
            other => panic!("{other:?}"),
        }
        assert_eq!(fresh.filters()[1].map(|f| f.bias_rad), Some(0.004));

        let mut bytes = std::fs::read(&path).unwrap();
        let last = bytes.len() - 1;
        bytes[last] ^= 0x80;
        std::fs::write(&path, bytes).unwrap();
        let mut fresh = Station::new(config.clone());
        assert!(matches!(
            restore(&mut fresh, &path, now),
            Restored::Ignored(CheckpointError::ChecksumMismatch { .. })
        ));
        assert_eq!(fresh.buffered_plots(), 0);
        let mut fresh = Station::new(config);
        assert!(matches!(
            restore(&mut fresh, &dir.path().join("none"), now),
            Restored::Missing
        ));
    }
}
