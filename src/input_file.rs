//! Reading the files pdimpact is given or finds in a folder (presets, hypotheses, `manifest.json`,
//! `sweep.json`, `jobs.json`, `summary.json`, the tables `view` shows, …), all through one door.
//!
//! A path can name something that is not a file to read: a FIFO (opening it waits for a writer that
//! never comes), a device such as `/dev/zero` (endless), a folder, or a symlink to one of them; or a
//! regular file far larger than anything pdimpact writes. Every reader here opens without waiting
//! (`O_NONBLOCK`), checks on the open descriptor that it is a regular file, and reads at most a cap,
//! so that each of those cases is a clear error at once instead of a hang or a process that eats the
//! memory. A leaf like [`crate::atomic`]: it uses only `std`, so `config`, `export` and `cli` can all
//! use it.

use std::fs::{File, OpenOptions};
use std::io::{self, Read};
use std::path::Path;

/// The cap for documents pdimpact reads whole (presets, hypotheses and its own JSON files): far above
/// the largest it writes (a `jobs.json` of 100 000 points is about 40 MB), far below what would
/// exhaust a machine's memory.
pub const DOCUMENT_CAP: u64 = 256 << 20;

/// Opens `path` for reading if it is a regular file (a symlink is followed to what it names).
///
/// Fails with [`io::ErrorKind::InvalidInput`] and a message saying what it is instead ("a FIFO", "a
/// character device", "a folder", …); the message does not repeat the path, the caller names it.
pub fn open_regular(path: &Path) -> io::Result<File> {
    let mut options = OpenOptions::new();
    options.read(true);
    #[cfg(unix)]
    {
        use std::os::unix::fs::OpenOptionsExt;
        // Opening a FIFO for reading waits for a writer unless O_NONBLOCK is given; regular files
        // ignore the flag.
        options.custom_flags(libc::O_NONBLOCK);
    }
    let file = options.open(path)?;
    let kind = file.metadata()?.file_type();
    if kind.is_file() {
        return Ok(file);
    }
    Err(io::Error::new(
        io::ErrorKind::InvalidInput,
        format!("{}, not a regular file", describe(&kind)),
    ))
}

/// The whole of the regular file `path`, at most `cap` bytes; a larger file is refused with
/// [`io::ErrorKind::InvalidData`] (nothing beyond `cap + 1` bytes is read).
pub fn read_bytes(path: &Path, cap: u64) -> io::Result<Vec<u8>> {
    let file = open_regular(path)?;
    let mut bytes = Vec::new();
    file.take(cap.saturating_add(1)).read_to_end(&mut bytes)?;
    if bytes.len() as u64 > cap {
        return Err(io::Error::new(
            io::ErrorKind::InvalidData,
            format!(
                "larger than {}, more than a pdimpact file of this kind can be",
                size_text(cap)
            ),
        ));
    }
    Ok(bytes)
}

/// [`read_bytes`] as UTF-8 text.
pub fn read_text(path: &Path, cap: u64) -> io::Result<String> {
    String::from_utf8(read_bytes(path, cap)?)
        .map_err(|e| io::Error::new(io::ErrorKind::InvalidData, format!("not UTF-8 text ({e})")))
}

/// "a FIFO", "a folder", … for a file that is not regular.
fn describe(kind: &std::fs::FileType) -> &'static str {
    if kind.is_dir() {
        return "a folder";
    }
    #[cfg(unix)]
    {
        use std::os::unix::fs::FileTypeExt;
        if kind.is_fifo() {
            return "a FIFO (named pipe)";
        }
        if kind.is_char_device() {
            return "a character device";
        }
        if kind.is_block_device() {
            return "a block device";
        }
        if kind.is_socket() {
            return "a socket";
        }
    }
    "not a file"
}

/// "256 MiB", "4 KiB", "100 bytes".
fn size_text(bytes: u64) -> String {
    match bytes {
        b if b >= 1 << 20 && b % (1 << 20) == 0 => format!("{} MiB", b >> 20),
        b if b >= 1 << 10 && b % (1 << 10) == 0 => format!("{} KiB", b >> 10),
        b => format!("{b} bytes"),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_regular_file_reads_whole_up_to_the_cap() {
        let dir = tempfile::tempdir().expect("temp dir");
        let path = dir.path().join("a.toml");
        std::fs::write(&path, "x = 1\n").expect("write");
        assert_eq!(read_text(&path, 6).expect("read"), "x = 1\n");
        let e = read_text(&path, 5).expect_err("one byte over the cap");
        assert_eq!(e.kind(), io::ErrorKind::InvalidData);
        assert!(e.to_string().contains("larger than 5 bytes"), "{e}");
    }

    #[test]
    fn a_symlink_to_a_regular_file_is_followed() {
        let dir = tempfile::tempdir().expect("temp dir");
        let path = dir.path().join("a.json");
        std::fs::write(&path, "{}").expect("write");
        let link = dir.path().join("link.json");
        std::os::unix::fs::symlink(&path, &link).expect("symlink");
        assert_eq!(read_text(&link, 100).expect("read"), "{}");
    }

    #[test]
    fn devices_folders_and_fifos_are_refused_at_once() {
        let dir = tempfile::tempdir().expect("temp dir");
        let fifo = dir.path().join("fifo");
        let c = std::ffi::CString::new(fifo.to_str().expect("utf-8")).expect("c string");
        // SAFETY: `c` is a valid NUL-terminated path for the duration of the call.
        assert_eq!(unsafe { libc::mkfifo(c.as_ptr(), 0o600) }, 0);
        let zero_link = dir.path().join("zero");
        std::os::unix::fs::symlink("/dev/zero", &zero_link).expect("symlink");
        for (path, what) in [
            (fifo.as_path(), "a FIFO (named pipe)"),
            (Path::new("/dev/zero"), "a character device"),
            (zero_link.as_path(), "a character device"),
            (dir.path(), "a folder"),
        ] {
            let e = read_text(path, DOCUMENT_CAP).expect_err("not a regular file");
            assert_eq!(e.kind(), io::ErrorKind::InvalidInput, "{path:?}");
            assert_eq!(e.to_string(), format!("{what}, not a regular file"));
        }
    }

    #[test]
    fn sizes_read_as_people_write_them() {
        assert_eq!(size_text(DOCUMENT_CAP), "256 MiB");
        assert_eq!(size_text(4096), "4 KiB");
        assert_eq!(size_text(5), "5 bytes");
    }
}
