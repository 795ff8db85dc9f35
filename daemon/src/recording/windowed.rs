//! Reading a recording file in windows: memory bounded by the window whatever the file's size, and the same
//! chunks and errors, at the same offsets, as reading the whole file into memory.
//!
//! Windows over the slice readers rather than readers over `std::io::Read`: resynchronisation searches byte by
//! byte and checks two frames ahead at each candidate, which on a slice stays simple, and one set of readers
//! then serves bytes in memory (detection, tests) and files alike.
//!
//! A window holds the file's bytes from some offset, preceded by the context its reader needs to know what it
//! knew there: the file headers (GPS's 2200-byte header, pcap's file header, pcapng's section header and
//! interface descriptions). A fresh reader over it reads the context as it read the file's beginning and goes
//! on from the offset. Each reader notes the first step that depended on where its bytes end (a frame the end
//! cut short, a frame ending exactly there, a search for a place to resume that ran into it): over the whole
//! file that step could have gone otherwise, so its result is dropped and the next window starts at it, while
//! every earlier step was decided on bytes the window held, exactly as on the whole file. When that step is
//! the window's first (a record or a damaged stretch longer than the window), the window doubles until it holds
//! the step or reaches the end of the file, where the reader's decisions are the whole file's. So memory is the
//! window, more only where one step needs more to decide as on the whole file: a record or damaged stretch longer
//! than the window, or a damaged length field claiming more (a classic pcap record header's at the damage, whose
//! error message says whether the file ends first; a pcapng block's, anywhere in the search for a place to
//! resume, whose closing copy of the length must be compared), up to what it claims or the end of the file.

use std::fs::File;
use std::io::{self, Read};
use std::path::Path;

use super::{read, Chunk, Detection, Format, RecordingError};

/// The window `azbias estimate` and `azbias decode` read recordings in: large enough that refills are rare
/// (a few per hundred megabytes), small next to the 128 MiB a day's estimate may take.
pub const WINDOW: usize = 16 << 20;

/// Opens a recording for [`read_file`]. Without a `given` format, its first [`WINDOW`] is read for
/// [`Format::detect_explained`] (`None` when nothing fits): a capture is recognised by its magic number and first
/// packet, a recorder file by what each framing makes of it, for which a window's worth is ample evidence.
pub fn open(path: &Path, given: Option<Format>) -> io::Result<(File, Option<Detection>)> {
    let detection = match given {
        Some(_) => None,
        None => {
            let mut start = Vec::new();
            File::open(path)?.take(WINDOW as u64).read_to_end(&mut start)?;
            Format::detect_explained(&start)
        }
    };
    Ok((File::open(path)?, detection))
}

/// Reads the recording `file` in windows of `window` bytes, handing every payload and every damaged part to
/// `sink` in file order, exactly as [`read`] over the whole file would. Returns the file's length.
pub fn read_file(
    mut file: impl Read,
    format: Format,
    window: usize,
    mut sink: impl FnMut(Result<Chunk<'_>, RecordingError>),
) -> io::Result<u64> {
    // The context, then the file's bytes from offset `base`.
    let mut bytes = Vec::new();
    let mut context_len = 0;
    let mut base = 0;
    let mut wanted = window.max(1);
    let mut file_ended = false;
    loop {
        let missing = (context_len + wanted).saturating_sub(bytes.len());
        if !file_ended && missing > 0 {
            bytes.reserve_exact(missing);
            let got = (&mut file).take(missing as u64).read_to_end(&mut bytes)?;
            file_ended = got < missing;
        }
        // Offsets the reader reports lie past the context (which it reads without a word).
        let in_file = |offset: usize| base + (offset - context_len);
        let mut chunks = read(&bytes, format);
        let restart = loop {
            let item = chunks.next();
            if let Some(restart) = chunks.restart().filter(|_| !file_ended) {
                break restart;
            }
            match item {
                Some(Ok(chunk)) => sink(Ok(Chunk {
                    offset: in_file(chunk.offset),
                    ..chunk
                })),
                Some(Err(error)) => sink(Err(RecordingError {
                    offset: in_file(error.offset),
                    resumed_at: error.resumed_at.map(in_file),
                    ..error
                })),
                None => {
                    // A reader gives up early only on an unreadable file header; the length counts the rest.
                    let rest = if file_ended {
                        0
                    } else {
                        io::copy(&mut file, &mut io::sink())?
                    };
                    return Ok((base + (bytes.len() - context_len)) as u64 + rest);
                }
            }
        };
        let mut context = Vec::new();
        for part in chunks.context().into_iter().filter(|part| part.end <= restart) {
            context.extend_from_slice(&bytes[part]);
        }
        let restart_in_file = in_file(restart);
        wanted = if restart_in_file == base {
            wanted * 2
        } else {
            window.max(1)
        };
        context_len = context.len();
        // In place: the bytes read but not yet used move to the front, after the context.
        bytes.splice(..restart, context);
        base = restart_in_file;
    }
}
