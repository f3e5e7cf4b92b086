//! Output files and standard output, for every crate of the workspace (this crate is the one
//! they all depend on).
//!
//! - [`write_atomic`] / [`write_bytes_atomic`]: every file the program writes (images, LUT files,
//!   exports, bench and quality JSON, reports, plots, screenshots, saved presets) goes to a
//!   temporary file in the target's own folder (same file system), is flushed and `fsync`ed,
//!   then renamed over the target. On any failure the temporary file is removed and an existing
//!   target is left untouched; the error reads "writing <path>: <why>".
//! - [`outln!`](crate::outln) / [`out!`](crate::out): `println!` / `print!` that end the program
//!   quietly with status [`BROKEN_PIPE_STATUS`] when standard output was closed early
//!   (`glints methods | head -1`) instead of panicking.

use std::fmt;
use std::fs::{File, OpenOptions};
use std::io::{self, BufWriter, Seek, SeekFrom, Write};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};

/// A file that could not be written: which and why.
#[derive(Debug, Clone, PartialEq)]
pub struct WriteError {
    pub path: PathBuf,
    pub why: String,
}

impl fmt::Display for WriteError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "writing {}: {}", self.path.display(), self.why)
    }
}

impl std::error::Error for WriteError {}

/// The file an encoder writes into: a buffered writer over the temporary file that remembers
/// the first I/O error, so that an encoder which wraps I/O errors in its own type (the `image`
/// crate reports a failed EXR write as "Format error decoding OpenExr") still gets the
/// operating system's reason ("No space left on device") into the message.
pub type Sink = BufWriter<Tracked>;

/// A file that records its first I/O error (see [`Sink`]).
pub struct Tracked {
    file: File,
    first_error: Option<String>,
}

impl Tracked {
    fn note<T>(&mut self, r: io::Result<T>) -> io::Result<T> {
        if let Err(e) = &r
            && self.first_error.is_none()
            && e.kind() != io::ErrorKind::Interrupted
        {
            self.first_error = Some(e.to_string());
        }
        r
    }
}

impl Write for Tracked {
    fn write(&mut self, buf: &[u8]) -> io::Result<usize> {
        let r = self.file.write(buf);
        self.note(r)
    }
    fn flush(&mut self) -> io::Result<()> {
        let r = self.file.flush();
        self.note(r)
    }
}

impl Seek for Tracked {
    fn seek(&mut self, pos: SeekFrom) -> io::Result<u64> {
        let r = self.file.seek(pos);
        self.note(r)
    }
}

/// Distinguishes the temporary files of one process (several threads may write at once).
static TEMP_COUNTER: AtomicU64 = AtomicU64::new(0);

/// Writes `path` with `write` (which fills the [`Sink`]) atomically: into a temporary file
/// `.<name>.<pid>-<n>.tmp` in the same folder, flushed and synced, then renamed over `path`.
/// When `write` or any step fails, the temporary file is removed and an existing `path` keeps
/// its old bytes. Details:
/// - the folder must exist (the error says so; callers create folders where a folder is
///   what the user named, e.g. `glints lut --out DIR`);
/// - a symbolic link is followed: its target is replaced, the link stays;
/// - an existing target that is not a regular file (a device such as `/dev/null`, a FIFO) is
///   written in place, since there is nothing to replace atomically; a folder is refused;
/// - a replaced file keeps its permissions.
///
/// A process killed during the write can leave the temporary file behind (never a partial
/// target).
pub fn write_atomic<F>(path: &Path, write: F) -> Result<(), WriteError>
where
    F: FnOnce(&mut Sink) -> io::Result<()>,
{
    let fail = |why: String| WriteError { path: path.to_path_buf(), why };
    let target = resolve_links(path);
    let existing = std::fs::metadata(&target).ok();
    if let Some(m) = &existing {
        if m.is_dir() {
            return Err(fail("is a folder; give a file name".into()));
        }
        if !m.is_file() {
            // A device or FIFO: write in place.
            let file = OpenOptions::new().write(true).truncate(true).open(&target).map_err(|e| fail(e.to_string()))?;
            return fill(file, write).map(|_| ()).map_err(fail);
        }
    }
    let name = target.file_name().ok_or_else(|| fail("has no file name".into()))?;
    let dir = match target.parent() {
        Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
        _ => PathBuf::from("."),
    };
    if !dir.is_dir() {
        return Err(fail(format!("folder {} does not exist; create it first", dir.display())));
    }
    let n = TEMP_COUNTER.fetch_add(1, Ordering::Relaxed);
    let tmp = dir.join(format!(".{}.{}-{n}.tmp", name.to_string_lossy(), std::process::id()));
    let file = OpenOptions::new().write(true).create_new(true).open(&tmp).map_err(|e| fail(format!("cannot create the temporary file {} ({e})", tmp.display())))?;
    let result = (|| {
        if let Some(m) = &existing {
            // Keep the replaced file's permissions (a failure here is not worth losing the output).
            let _ = file.set_permissions(m.permissions());
        }
        let file = fill(file, write)?;
        file.sync_all().map_err(|e| e.to_string())?;
        drop(file);
        std::fs::rename(&tmp, &target).map_err(|e| format!("cannot rename the temporary file {} over it ({e})", tmp.display()))
    })();
    if let Err(why) = result {
        let _ = std::fs::remove_file(&tmp);
        return Err(fail(why));
    }
    // Make the rename itself durable where the platform allows syncing a folder (best effort).
    if let Ok(d) = File::open(&dir) {
        let _ = d.sync_all();
    }
    Ok(())
}

/// [`write_atomic`] of bytes already in memory.
pub fn write_bytes_atomic(path: &Path, bytes: &[u8]) -> Result<(), WriteError> {
    write_atomic(path, |w| w.write_all(bytes))
}

/// Runs the encoder over the file and flushes it; the error is the first I/O error seen, else
/// the encoder's own.
fn fill<F>(file: File, write: F) -> Result<File, String>
where
    F: FnOnce(&mut Sink) -> io::Result<()>,
{
    let mut sink = BufWriter::with_capacity(1 << 16, Tracked { file, first_error: None });
    let r = write(&mut sink).and_then(|()| sink.flush());
    let mut t = match sink.into_inner() {
        Ok(t) => t,
        Err(e) => {
            let (err, t) = e.into_parts();
            return Err(t.get_ref().first_error.clone().unwrap_or_else(|| err.to_string()));
        }
    };
    match r {
        Ok(()) => Ok(t.file),
        Err(e) => Err(t.first_error.take().unwrap_or_else(|| e.to_string())),
    }
}

/// The file a path names after following symbolic links (a dangling link names its target).
fn resolve_links(path: &Path) -> PathBuf {
    let is_link = std::fs::symlink_metadata(path).is_ok_and(|m| m.file_type().is_symlink());
    if !is_link {
        return path.to_path_buf();
    }
    if let Ok(p) = std::fs::canonicalize(path) {
        return p;
    }
    match std::fs::read_link(path) {
        Ok(t) => path.parent().map(|d| d.join(&t)).unwrap_or(t),
        Err(_) => path.to_path_buf(),
    }
}

/// Exit status when standard output is closed early: 141 = 128 + SIGPIPE (13), what a shell
/// reports for a program ended by the broken pipe (the convention of `cat`, `yes`, ...), so
/// `set -o pipefail` scripts see the same status as with any Unix tool. Rust ignores SIGPIPE
/// and the workspace forbids the `unsafe` needed to restore it, hence an ordinary exit.
pub const BROKEN_PIPE_STATUS: i32 = 141;

/// Writes to standard output; a closed pipe ends the program quietly with
/// [`BROKEN_PIPE_STATUS`]; any other failure (e.g. a full disk behind `> file`) is reported on
/// standard error with status 1. Used by [`outln!`](crate::outln) and [`out!`](crate::out).
pub fn print_stdout(args: fmt::Arguments<'_>) {
    let mut o = io::stdout().lock();
    if let Err(e) = o.write_fmt(args).and_then(|()| o.flush()) {
        exit_for_stdout_error(&e);
    }
}

/// What a failed write to standard output ends with (see [`print_stdout`]).
pub fn exit_for_stdout_error(e: &io::Error) -> ! {
    if e.kind() == io::ErrorKind::BrokenPipe {
        std::process::exit(BROKEN_PIPE_STATUS);
    }
    eprintln!("error: writing to standard output: {e}");
    std::process::exit(1);
}

/// `println!` that ends quietly (status 141) on a closed standard output.
#[macro_export]
macro_rules! outln {
    () => { $crate::io::print_stdout(format_args!("\n")) };
    ($($t:tt)*) => { $crate::io::print_stdout(format_args!("{}\n", format_args!($($t)*))) };
}

/// `print!` that ends quietly (status 141) on a closed standard output.
#[macro_export]
macro_rules! out {
    ($($t:tt)*) => { $crate::io::print_stdout(format_args!($($t)*)) };
}

#[cfg(test)]
mod tests {
    use super::*;

    fn dir(name: &str) -> PathBuf {
        let d = std::env::temp_dir().join(format!("glints-io-{}-{name}", std::process::id()));
        let _ = std::fs::remove_dir_all(&d);
        std::fs::create_dir_all(&d).unwrap();
        d
    }

    fn entries(d: &Path) -> Vec<String> {
        let mut v: Vec<String> = std::fs::read_dir(d).unwrap().map(|e| e.unwrap().file_name().to_string_lossy().into_owned()).collect();
        v.sort();
        v
    }

    #[test]
    fn a_write_that_fails_midway_leaves_the_old_file_and_no_temporary() {
        // Would catch writing in place (the old bytes truncated), a temporary file left
        // behind, or an error that does not name the file.
        let d = dir("midway");
        let p = d.join("out.png");
        std::fs::write(&p, b"the good old image").unwrap();
        let e = write_atomic(&p, |w| {
            w.write_all(&[7u8; 100_000])?; // more than the buffer: some bytes reach the file
            Err(io::Error::other("encoder gave up"))
        })
        .unwrap_err();
        assert_eq!(std::fs::read(&p).unwrap(), b"the good old image");
        assert_eq!(entries(&d), ["out.png"], "a temporary file was left behind");
        assert_eq!(e.to_string(), format!("writing {}: encoder gave up", p.display()));
        // Without an old file, nothing at all is left.
        let q = d.join("new.exr");
        assert!(write_atomic(&q, |w| w.write_all(b"half").and(Err(io::Error::other("no")))).is_err());
        assert_eq!(entries(&d), ["out.png"]);
    }

    #[test]
    fn a_successful_write_replaces_the_file_and_keeps_links_and_permissions() {
        let d = dir("ok");
        let p = d.join("a.json");
        std::fs::write(&p, b"old").unwrap();
        write_bytes_atomic(&p, b"new contents").unwrap();
        assert_eq!(std::fs::read(&p).unwrap(), b"new contents");
        assert_eq!(entries(&d), ["a.json"]);
        #[cfg(unix)]
        {
            use std::os::unix::fs::PermissionsExt;
            std::fs::set_permissions(&p, std::fs::Permissions::from_mode(0o640)).unwrap();
            let link = d.join("link.json");
            std::os::unix::fs::symlink(&p, &link).unwrap();
            write_bytes_atomic(&link, b"through the link").unwrap();
            assert!(std::fs::symlink_metadata(&link).unwrap().file_type().is_symlink(), "the link was replaced by a file");
            assert_eq!(std::fs::read(&p).unwrap(), b"through the link");
            assert_eq!(std::fs::metadata(&p).unwrap().permissions().mode() & 0o777, 0o640);
        }
    }

    #[test]
    fn a_missing_folder_or_a_folder_as_target_is_refused_and_creates_nothing() {
        let d = dir("refused");
        let e = write_bytes_atomic(&d.join("no/such/x.png"), b"x").unwrap_err().to_string();
        assert!(e.starts_with("writing ") && e.contains("does not exist"), "{e}");
        std::fs::create_dir(d.join("sub")).unwrap();
        let e = write_bytes_atomic(&d.join("sub"), b"x").unwrap_err().to_string();
        assert!(e.contains("is a folder"), "{e}");
        assert_eq!(entries(&d), ["sub"]);
        assert!(entries(&d.join("sub")).is_empty());
    }

    #[cfg(target_os = "linux")]
    #[test]
    fn a_full_disk_names_the_file_and_the_reason() {
        // /dev/full fails every write with ENOSPC: a device is written in place, and the
        // operating system's reason reaches the message even when the encoder wraps it.
        let e = write_atomic(Path::new("/dev/full"), |w| {
            w.write_all(&[1u8; 1 << 17]).map_err(|_| io::Error::other("Format error decoding OpenExr"))
        })
        .unwrap_err()
        .to_string();
        assert!(e.starts_with("writing /dev/full: ") && e.contains("No space left on device"), "{e}");
        assert!(!e.contains("decoding"), "{e}");
        // Small writes fail at the final flush, which is reported the same way.
        let e = write_bytes_atomic(Path::new("/dev/full"), b"tiny").unwrap_err().to_string();
        assert!(e.contains("No space left on device"), "{e}");
    }
}
