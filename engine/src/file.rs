//! The rules every file the project reads follows, in one place.
//!
//! - **Regular files only.** A named pipe, a device, a socket or a folder
//!   is refused by name before it is opened, so no reader blocks on a pipe
//!   nor reads `/dev/zero` until memory runs out.
//! - **A size cap per format**, enforced by a bounded read (never by the
//!   size the file claims): the error names the cap.
//! - **Text:** UTF-8; a leading byte-order mark is accepted and dropped;
//!   lines end in LF, CRLF or CR (old Mac), all read alike.
//!
//! Messages escape what they quote ([`crate::escape`]).
//!
//! Where there is no filesystem (`wasm32-unknown-unknown`, the browser), every
//! read and listing goes to the [`Bundle`] given to [`mount`] instead.

use std::borrow::Cow;
use std::io::Read;
use std::path::{Path, PathBuf};

use crate::bundle::Bundle;
use crate::error::FileError;

/// Whether this target has no filesystem: its files come from [`mount`].
const NO_FILESYSTEM: bool = cfg!(all(target_arch = "wasm32", target_os = "unknown"));

/// The bundle read in place of the filesystem ([`NO_FILESYSTEM`]).
static MOUNTED: std::sync::OnceLock<Bundle> = std::sync::OnceLock::new();

/// Gives the files that every read of this module will find, on a target
/// without a filesystem (elsewhere they are kept and never read). The first
/// bundle mounted stays: `false` when one already was.
pub fn mount(bundle: Bundle) -> bool {
    MOUNTED.set(bundle).is_ok()
}

/// The mounted bundle where reads go to it.
fn mounted() -> Option<&'static Bundle> {
    if NO_FILESYSTEM {
        Some(MOUNTED.get_or_init(Bundle::default))
    } else {
        None
    }
}

/// The entries of folder `dir`, sorted by path: each path and whether it is
/// a folder (a link to a folder is not one, so walks never loop).
///
/// Errors, at line 0 of `dir`: `cannot read folder: ...`.
pub fn entries(dir: &Path) -> Result<Vec<(PathBuf, bool)>, FileError> {
    let cannot = |e: &dyn std::fmt::Display| {
        FileError::new(dir.display().to_string(), 0, format!("cannot read folder: {e}"))
    };
    if let Some(b) = mounted() {
        return b
            .entries(dir)
            .ok_or_else(|| cannot(&"not a folder of the bundled files"));
    }
    let mut out: Vec<(PathBuf, bool)> = std::fs::read_dir(dir)
        .map_err(|e| cannot(&e))?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .map(|p| {
            let is_dir = std::fs::symlink_metadata(&p).is_ok_and(|m| m.is_dir());
            (p, is_dir)
        })
        .collect();
    out.sort();
    Ok(out)
}

/// Whether `path` is a regular file (links followed).
#[must_use]
pub fn is_file(path: &Path) -> bool {
    match mounted() {
        Some(b) => b.get(path).is_some(),
        None => path.is_file(),
    }
}

/// The UTF-8 byte-order mark.
const BOM: &[u8] = b"\xEF\xBB\xBF";

/// What kind of thing `meta` describes, when it is not a regular file.
fn not_regular(meta: &std::fs::Metadata) -> Option<&'static str> {
    let kind = meta.file_type();
    if kind.is_file() {
        return None;
    }
    if kind.is_dir() {
        return Some("a folder");
    }
    #[cfg(unix)]
    {
        use std::os::unix::fs::FileTypeExt;
        if kind.is_fifo() {
            return Some("a named pipe");
        }
        if kind.is_char_device() || kind.is_block_device() {
            return Some("a device");
        }
        if kind.is_socket() {
            return Some("a socket");
        }
    }
    Some("not a regular file")
}

/// Opens `path` for reading if it is a regular file.
///
/// Errors, at line 0 of `path`: it cannot be opened (missing, no
/// permission), or it is not a regular file (`not a regular file: a named
/// pipe`; links are followed, so a link to `/dev/zero` is a device). The
/// kind is checked before opening, since opening a pipe blocks, and again
/// on what was opened.
pub fn open_regular(path: &Path) -> Result<std::fs::File, FileError> {
    let shown = path.display().to_string();
    let cannot = |e: std::io::Error| FileError::new(&shown, 0, format!("cannot read: {e}"));
    let refuse = |kind: &str| FileError::new(&shown, 0, format!("not a regular file: {kind}"));
    if let Some(kind) = not_regular(&std::fs::metadata(path).map_err(cannot)?) {
        return Err(refuse(kind));
    }
    let file = std::fs::File::open(path).map_err(cannot)?;
    if let Some(kind) = not_regular(&file.metadata().map_err(cannot)?) {
        return Err(refuse(kind));
    }
    Ok(file)
}

/// Reads at most `max_bytes` of the regular file `path` ([`open_regular`]).
///
/// A longer file is an error at line 0: `file too large: more than N
/// bytes`. The read itself is bounded, so a file that grows while it is
/// read cannot exceed the cap either.
pub fn read_bytes(path: &Path, max_bytes: u64) -> Result<Vec<u8>, FileError> {
    let shown = path.display().to_string();
    if let Some(b) = mounted() {
        let bytes = b
            .get(path)
            .ok_or_else(|| FileError::new(&shown, 0, "cannot read: not among the bundled files"))?;
        if bytes.len() as u64 > max_bytes {
            return Err(FileError::new(
                &shown,
                0,
                format!("file too large: more than {max_bytes} bytes"),
            ));
        }
        return Ok(bytes.to_vec());
    }
    let file = open_regular(path)?;
    let cannot = |e: std::io::Error| FileError::new(&shown, 0, format!("cannot read: {e}"));
    let mut bytes = Vec::new();
    file.take(max_bytes.saturating_add(1))
        .read_to_end(&mut bytes)
        .map_err(cannot)?;
    if bytes.len() as u64 > max_bytes {
        return Err(FileError::new(
            &shown,
            0,
            format!("file too large: more than {max_bytes} bytes"),
        ));
    }
    Ok(bytes)
}

/// `bytes` without a leading UTF-8 byte-order mark.
#[must_use]
pub fn strip_bom(bytes: &[u8]) -> &[u8] {
    bytes.strip_prefix(BOM).unwrap_or(bytes)
}

/// The lines of `bytes`, each without its ending: LF, CRLF and a lone CR
/// all end a line. A final ending starts no further line; empty input has
/// no lines.
pub fn lines(bytes: &[u8]) -> impl Iterator<Item = &[u8]> {
    let mut rest = Some(bytes).filter(|b| !b.is_empty());
    std::iter::from_fn(move || {
        let text = rest?;
        match text.iter().position(|&b| b == b'\n' || b == b'\r') {
            None => {
                rest = None;
                Some(text)
            }
            Some(end) => {
                let skip = if text[end..].starts_with(b"\r\n") { 2 } else { 1 };
                rest = Some(&text[end + skip..]).filter(|r| !r.is_empty());
                Some(&text[..end])
            }
        }
    })
}

/// The 1-based line of byte `offset` in `bytes`, under the rules of [`lines`].
#[must_use]
pub fn line_at(bytes: &[u8], offset: usize) -> usize {
    let head = &bytes[..offset.min(bytes.len())];
    let crlf = head.windows(2).filter(|w| w == b"\r\n").count();
    head.iter().filter(|&&b| b == b'\n' || b == b'\r').count() - crlf + 1
}

/// The 1-based line of byte `offset` in a text whose lines end in LF (as
/// [`decode`] leaves them).
#[must_use]
pub fn line_of(text: &str, offset: usize) -> usize {
    let end = offset.min(text.len());
    text.as_bytes()[..end].iter().filter(|&&b| b == b'\n').count() + 1
}

/// The text of `bytes` under the rules above.
///
/// A byte-order mark is dropped, CRLF and CR turn into LF (so line numbers stay
/// those of the file). Invalid UTF-8 is an error at the line of the first bad
/// byte; `path` only names the file.
pub fn decode<'a>(path: &str, bytes: &'a [u8]) -> Result<Cow<'a, str>, FileError> {
    let bytes = strip_bom(bytes);
    let text = std::str::from_utf8(bytes)
        .map_err(|e| FileError::new(path, line_at(bytes, e.valid_up_to()), "not valid UTF-8 text"))?;
    if !text.contains('\r') {
        return Ok(Cow::Borrowed(text));
    }
    Ok(Cow::Owned(text.replace("\r\n", "\n").replace('\r', "\n")))
}

/// Reads the text file `path`: [`read_bytes`] with its cap, then [`decode`].
pub fn read_text(path: &Path, max_bytes: u64) -> Result<String, FileError> {
    let bytes = read_bytes(path, max_bytes)?;
    decode(&path.display().to_string(), &bytes).map(Cow::into_owned)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn split(s: &str) -> Vec<&str> {
        lines(s.as_bytes())
            .map(|l| std::str::from_utf8(l).unwrap())
            .collect()
    }

    #[test]
    fn every_line_ending_reads_alike() {
        assert_eq!(split("a\nb\nc\n"), ["a", "b", "c"]);
        assert_eq!(split("a\r\nb\r\nc"), ["a", "b", "c"]);
        assert_eq!(split("a\rb\rc\r"), ["a", "b", "c"]);
        assert_eq!(split("a\n\nb"), ["a", "", "b"]);
        assert_eq!(split("a\r\rb"), ["a", "", "b"]);
        assert_eq!(split("a\n\r\nb"), ["a", "", "b"]);
        assert!(split("").is_empty());
        assert_eq!(split("\n"), [""]);
    }

    #[test]
    fn lines_are_counted_as_they_are_split() {
        for text in ["a\nb\nxc", "a\r\nb\r\nxc", "a\rb\rxc", "a\r\n\rxc"] {
            let at = text.find('x').unwrap();
            assert_eq!(line_at(text.as_bytes(), at), 3, "{text:?}");
            assert_eq!(line_at(text.as_bytes(), 0), 1);
        }
        assert_eq!(line_of("a\nb\nc", 0), 1);
        assert_eq!(line_of("a\nb\nc", 2), 2);
        assert_eq!(line_of("a\nb\nc", 99), 3);
    }

    #[test]
    fn decoding_drops_the_mark_and_unifies_endings() {
        assert_eq!(decode("f", b"\xEF\xBB\xBFa = 1\n").unwrap(), "a = 1\n");
        assert!(matches!(decode("f", b"a\nb").unwrap(), Cow::Borrowed(_)));
        assert_eq!(decode("f", b"a\r\nb\rc").unwrap(), "a\nb\nc");
        let e = decode("f", b"ok\r\xff").unwrap_err();
        assert_eq!(e.to_string(), "f:2: not valid UTF-8 text");
    }

    #[test]
    fn only_regular_files_are_read_and_the_cap_holds() {
        let dir = std::env::temp_dir().join(format!("ossos-text-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let file = dir.join("f.txt");
        std::fs::write(&file, "12345").unwrap();
        assert_eq!(read_bytes(&file, 5).unwrap(), b"12345");
        let e = read_bytes(&file, 4).unwrap_err();
        assert_eq!(e.message, "file too large: more than 4 bytes");
        let e = read_bytes(&dir, 4).unwrap_err();
        assert_eq!(e.message, "not a regular file: a folder");
        #[cfg(unix)]
        {
            let e = read_bytes(Path::new("/dev/zero"), 1 << 20).unwrap_err();
            assert_eq!(e.message, "not a regular file: a device");
        }
        let e = read_bytes(&dir.join("missing"), 4).unwrap_err();
        assert!(e.message.starts_with("cannot read: "), "{e}");
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
