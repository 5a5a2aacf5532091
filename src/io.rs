//! Output files, for every command and report that writes one: where a path really leads,
//! a check that it can be written before any work starts, the write itself (whole, with
//! [`write_atomic`], or streamed, with [`OutputFile`]), and the user-error type that the
//! command line turns into exit status 2. Below `cli` and `report`, which both use it.
//!
//! What `--output`, `--trace` and `--out` do with what the path names:
//! - a regular file or a new name: the bytes go to a temporary file created exclusively,
//!   with a random name, beside it (`.bogieopt-NAME.PID-HOST.XXXXXXXX.tmp`), then are
//!   renamed over it, so a reader never sees a half-written file and an interrupted run
//!   leaves the old one intact; a failed write removes the temporary, and the next write
//!   of the same file removes those that killed runs on this machine left;
//! - a symbolic link: the link is followed (to the end of a chain) and the target is
//!   replaced atomically as above, so the link stays a link;
//! - a fifo, character or block device or socket (`/dev/stdout`, `/dev/null`, a named
//!   pipe): written directly, streaming, never replaced;
//! - a folder: refused.

use std::collections::HashMap;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};
use std::sync::Mutex;

/// A user error (bad input, an unwritable output): the command line exits with status 2.
#[derive(Debug)]
pub struct UsageError(pub String);

impl std::fmt::Display for UsageError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.0)
    }
}
impl std::error::Error for UsageError {}

/// A [`UsageError`] with `msg`.
pub fn usage(msg: impl Into<String>) -> anyhow::Error {
    anyhow::Error::new(UsageError(msg.into()))
}

/// Prefix of every temporary file this program creates; `remove_stale_temporaries`
/// removes only names with this prefix and the `.tmp` suffix.
pub const TEMP_PREFIX: &str = ".bogieopt-";
pub const TEMP_SUFFIX: &str = ".tmp";

/// Where the bytes for a path go.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Destination {
    /// Replace this regular file (or create it) atomically.
    Replace(PathBuf),
    /// Write straight into this fifo, device or socket.
    Stream(PathBuf),
}

/// Follows symbolic links from `path` to what they finally name (which need not exist).
fn resolve_links(path: &Path) -> std::io::Result<PathBuf> {
    let mut p = path.to_path_buf();
    for _ in 0..40 {
        match std::fs::symlink_metadata(&p) {
            Ok(m) if m.file_type().is_symlink() => {
                let target = std::fs::read_link(&p)?;
                p = if target.is_absolute() { target } else { p.parent().unwrap_or(Path::new("")).join(target) };
            }
            _ => return Ok(p),
        }
    }
    Err(std::io::Error::other("too many levels of symbolic links"))
}

/// Which of this process's own standard streams `path` names (1: `/dev/stdout`,
/// `/dev/fd/1`, `/proc/self/fd/1`; 2: the same for standard error), if any. Those are
/// written through the process's own handle, which keeps what the shell set up: a pipe,
/// a file opened with `>` (after what the script wrote before) or `>>` (appending).
/// Opening the path instead would start a new description of the file at offset 0.
fn own_stream(path: &Path) -> Option<u8> {
    let s = path.to_str()?;
    match s {
        "/dev/stdout" | "/dev/fd/1" | "/proc/self/fd/1" => Some(1),
        "/dev/stderr" | "/dev/fd/2" | "/proc/self/fd/2" => Some(2),
        _ => None,
    }
}

/// A writer into standard output (1) or standard error (2).
fn std_writer(fd: u8) -> Box<dyn Write + Send> {
    if fd == 1 {
        Box::new(std::io::stdout())
    } else {
        Box::new(std::io::stderr())
    }
}

/// What writing `path` will do (see the module documentation); errors name the path.
pub fn destination(path: &Path) -> anyhow::Result<Destination> {
    if own_stream(path).is_some() {
        return Ok(Destination::Stream(path.to_path_buf()));
    }
    // What the kernel reaches through the path first: a fifo, device or socket is written
    // through the path itself. `/dev/stdout` into a pipe is `/proc/self/fd/1`, a link to
    // `pipe:[N]`, which names no file that `resolve_links` could follow.
    if let Ok(m) = std::fs::metadata(path) {
        if !m.is_dir() && !m.is_file() {
            return Ok(Destination::Stream(path.to_path_buf()));
        }
    }
    let target = resolve_links(path).map_err(|e| usage(format!("{}: cannot resolve the link: {e}", path.display())))?;
    match std::fs::metadata(&target) {
        Ok(m) if m.is_dir() => Err(usage(format!("{} is a folder, not a file", path.display()))),
        Ok(m) if m.is_file() => Ok(Destination::Replace(target)),
        Ok(_) => Ok(Destination::Stream(target)),
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => Ok(Destination::Replace(target)),
        Err(e) => Err(usage(format!("{}: {e}", path.display()))),
    }
}

/// The folder a replaced file lives in.
fn folder_of(path: &Path) -> &Path {
    path.parent().filter(|p| !p.as_os_str().is_empty()).unwrap_or(Path::new("."))
}

/// This machine's name as it goes into a temporary's name: letters, digits, `-` and `_`
/// (anything else `_`), at most 32 bytes.
fn host_tag() -> &'static str {
    static TAG: std::sync::OnceLock<String> = std::sync::OnceLock::new();
    TAG.get_or_init(|| {
        let raw = std::fs::read_to_string("/proc/sys/kernel/hostname")
            .ok()
            .or_else(|| std::env::var("HOSTNAME").ok())
            .unwrap_or_default();
        let tag: String = raw
            .trim()
            .chars()
            .map(|c| if c.is_ascii_alphanumeric() || c == '-' || c == '_' { c } else { '_' })
            .take(32)
            .collect();
        if tag.is_empty() {
            "host".into()
        } else {
            tag
        }
    })
}

/// The start of the temporary names for `target`: the prefix and at most 64 bytes of the
/// file's name (so a long name still leaves room for the rest), then a dot.
fn temp_stem(target: &Path) -> String {
    let name = target.file_name().map(|n| n.to_string_lossy().to_string()).unwrap_or_else(|| "out".into());
    let mut short: String = String::new();
    for ch in name.chars() {
        if short.len() + ch.len_utf8() > 64 {
            break;
        }
        short.push(ch);
    }
    format!("{TEMP_PREFIX}{short}.")
}

/// A temporary file for `target`, created exclusively beside it:
/// `.bogieopt-NAME.PID-HOST.RANDOM.tmp`. The owner's process id and machine let a later
/// write of the same file remove the temporaries that killed runs left
/// ([`remove_dead_temporaries`]).
fn temp_in(target: &Path) -> std::io::Result<tempfile::NamedTempFile> {
    let stem = temp_stem(target);
    remove_dead_temporaries(folder_of(target), &stem);
    tempfile::Builder::new()
        .prefix(&format!("{stem}{}-{}.", std::process::id(), host_tag()))
        .suffix(TEMP_SUFFIX)
        .rand_bytes(8)
        .tempfile_in(folder_of(target))
}

/// Removes, from `dir`, the temporaries named `STEM PID-HOST.RANDOM.tmp` (regular files
/// only, never a link) whose owner ran on this machine and is no longer alive: what a
/// `kill -9` or a power cut left of an earlier write of the same file. A live process's
/// temporary, another machine's (a shared cluster folder) and anything else are kept.
/// Only where `/proc` tells which processes live (Linux); best effort, errors ignored.
fn remove_dead_temporaries(dir: &Path, stem: &str) {
    if !Path::new("/proc/self").exists() {
        return;
    }
    let Ok(entries) = std::fs::read_dir(dir) else { return };
    let me = std::process::id();
    for e in entries.flatten() {
        let name = e.file_name().to_string_lossy().to_string();
        let Some(rest) = name.strip_prefix(stem).and_then(|r| r.strip_suffix(TEMP_SUFFIX)) else { continue };
        let Some((owner, _random)) = rest.rsplit_once('.') else { continue };
        let Some((pid, host)) = owner.split_once('-') else { continue };
        let Ok(pid) = pid.parse::<u32>() else { continue };
        if host != host_tag() || pid == me || Path::new(&format!("/proc/{pid}")).exists() {
            continue;
        }
        if e.file_type().is_ok_and(|t| t.is_file()) {
            let _ = std::fs::remove_file(e.path());
        }
    }
}

/// Whether two destinations write the same file or stream (a relative and an absolute
/// name of one file are the same).
pub fn same_destination(a: &Destination, b: &Destination) -> bool {
    let norm = |p: &Path| -> PathBuf {
        let dir = folder_of(p).canonicalize().unwrap_or_else(|_| folder_of(p).to_path_buf());
        dir.join(p.file_name().unwrap_or_default())
    };
    match (a, b) {
        (Destination::Replace(x), Destination::Replace(y)) => norm(x) == norm(y),
        (Destination::Stream(x), Destination::Stream(y)) => x == y,
        _ => false,
    }
}

/// Checks, before any work, that `path` can be written: its folder exists and takes a new
/// file (a temporary is created and removed again). A stream is only checked to exist.
/// Errors are user errors (exit 2) naming the path.
pub fn check_writable(path: &Path, flag: &str) -> anyhow::Result<Destination> {
    let d = destination(path).map_err(|e| usage(format!("{flag}: {e:#}")))?;
    if let Destination::Replace(target) = &d {
        let dir = folder_of(target);
        match std::fs::metadata(dir) {
            Ok(m) if m.is_dir() => {}
            Ok(_) => return Err(usage(format!("{flag}: {}: {} is not a folder", path.display(), dir.display()))),
            Err(e) => return Err(usage(format!("{flag}: {}: folder {}: {e}", path.display(), dir.display()))),
        }
        temp_in(target).map_err(|e| usage(format!("{flag}: cannot write {}: {e}", path.display())))?;
        if let Ok(m) = std::fs::metadata(target) {
            if m.permissions().readonly() {
                return Err(usage(format!("{flag}: {} is read-only", path.display())));
            }
        }
    }
    Ok(d)
}

/// Whether a new file can be created in the folder `dir` (one is created and removed).
fn takes_new_entry(dir: &Path) -> std::io::Result<()> {
    tempfile::Builder::new().prefix(TEMP_PREFIX).suffix(TEMP_SUFFIX).tempfile_in(dir).map(drop)
}

/// Checks, before any work, that the folder `dir` named by `flag` (`--plots`) exists and
/// can be written, or can be created (its nearest existing ancestor is a folder).
pub fn check_folder(dir: &Path, flag: &str) -> anyhow::Result<()> {
    match std::fs::metadata(dir) {
        Ok(m) if m.is_dir() => {
            takes_new_entry(dir).map_err(|e| usage(format!("{flag}: cannot write into {}: {e}", dir.display())))
        }
        Ok(_) => Err(usage(format!("{flag}: {} is not a folder", dir.display()))),
        Err(_) => {
            let mut up = dir.parent();
            while let Some(p) = up {
                let p = if p.as_os_str().is_empty() { Path::new(".") } else { p };
                match std::fs::metadata(p) {
                    // The folder will be created in `p`: it must take a new entry.
                    Ok(m) if m.is_dir() => {
                        return takes_new_entry(p).map_err(|e| {
                            usage(format!("{flag}: cannot create {} in {}: {}", dir.display(), p.display(), plain(&e)))
                        })
                    }
                    Ok(_) => return Err(usage(format!("{flag}: {}: {} is not a folder", dir.display(), p.display()))),
                    Err(_) => up = p.parent(),
                }
            }
            Ok(())
        }
    }
}

/// Writes `bytes` to `path` as the module documentation says. Errors name the path.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> anyhow::Result<()> {
    let ctx = |e: std::io::Error| anyhow::anyhow!("cannot write {}: {e}", path.display());
    match destination(path)? {
        Destination::Stream(p) => {
            let mut f: Box<dyn Write + Send> = match own_stream(&p) {
                Some(fd) => std_writer(fd),
                None => Box::new(std::fs::OpenOptions::new().write(true).open(&p).map_err(ctx)?),
            };
            match f.write_all(bytes).and_then(|_| f.flush()) {
                Ok(()) => {}
                // A closed pipe downstream (`| head`): end quietly, as a filter does.
                Err(e) if e.kind() == std::io::ErrorKind::BrokenPipe => {}
                Err(e) => return Err(ctx(e)),
            }
            test_hook(&p);
            Ok(())
        }
        Destination::Replace(target) => {
            let mut tmp = temp_in(&target).map_err(ctx)?;
            // An error before `persist` drops `tmp`, which removes the temporary file.
            test_fail_hook(&target).map_err(ctx)?;
            tmp.write_all(bytes).map_err(ctx)?;
            tmp.as_file().sync_all().map_err(ctx)?;
            set_mode(&tmp, &target);
            test_hook(tmp.path());
            tmp.persist(&target).map_err(|e| ctx(e.error))?;
            test_hook(&target);
            Ok(())
        }
    }
}

/// A file written as it is produced (a study's rows) that appears only when committed,
/// with [`write_atomic`]'s rules: a regular file or a new name gets an exclusive temporary
/// beside it, renamed over it by [`OutputFile::commit`] (dropped uncommitted, the temporary
/// is removed and the old file is intact); a fifo, device or socket is written directly.
pub struct OutputFile {
    path: PathBuf,
    sink: Option<FileSink>,
}

enum FileSink {
    Replace { tmp: BufWriter<tempfile::NamedTempFile>, target: PathBuf },
    Stream(BufWriter<Box<dyn Write + Send>>),
}

impl OutputFile {
    /// Opens `path` for writing (a user error naming the path when it cannot be).
    pub fn create(path: &Path) -> anyhow::Result<OutputFile> {
        let ctx = |e: std::io::Error| usage(format!("cannot write {}: {e}", path.display()));
        let sink = match destination(path)? {
            Destination::Stream(p) => FileSink::Stream(BufWriter::new(match own_stream(&p) {
                Some(fd) => std_writer(fd),
                None => Box::new(std::fs::OpenOptions::new().write(true).open(&p).map_err(ctx)?),
            })),
            Destination::Replace(target) => {
                let tmp = temp_in(&target).map_err(ctx)?;
                FileSink::Replace { tmp: BufWriter::with_capacity(1 << 20, tmp), target }
            }
        };
        Ok(OutputFile { path: path.to_path_buf(), sink: Some(sink) })
    }

    /// Finishes the file: renames the temporary into place (or flushes the stream).
    pub fn commit(mut self) -> anyhow::Result<()> {
        let ctx = |e: std::io::Error| anyhow::anyhow!("cannot write {}: {e}", self.path.display());
        match self.sink.take().expect("committed once") {
            FileSink::Stream(mut w) => match w.flush() {
                Err(e) if e.kind() != std::io::ErrorKind::BrokenPipe => Err(ctx(e)),
                _ => Ok(()),
            },
            FileSink::Replace { tmp, target } => {
                let tmp = tmp.into_inner().map_err(|e| ctx(e.into_error()))?;
                test_fail_hook(&target).map_err(ctx)?;
                tmp.as_file().sync_all().map_err(ctx)?;
                set_mode(&tmp, &target);
                test_hook(tmp.path());
                tmp.persist(&target).map_err(|e| ctx(e.error))?;
                test_hook(&target);
                Ok(())
            }
        }
    }
}

impl OutputFile {
    /// A write error as the user should read it: naming the output, not the temporary.
    fn named(&self, e: std::io::Error) -> std::io::Error {
        std::io::Error::new(e.kind(), format!("cannot write {}: {}", self.path.display(), plain(&e)))
    }
}

/// An io error's message without the path that `tempfile` appends (` at path "…"`).
fn plain(e: &std::io::Error) -> String {
    let m = e.to_string();
    match m.find(" at path \"") {
        Some(i) => m[..i].to_string(),
        None => m,
    }
}

impl Write for OutputFile {
    fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
        let r = match self.sink.as_mut().expect("open") {
            FileSink::Replace { tmp, target } => test_fail_hook_on_write(target).and_then(|_| tmp.write(buf)),
            FileSink::Stream(w) => w.write(buf),
        };
        r.map_err(|e| if e.kind() == std::io::ErrorKind::BrokenPipe { e } else { self.named(e) })
    }
    fn flush(&mut self) -> std::io::Result<()> {
        let r = match self.sink.as_mut().expect("open") {
            FileSink::Replace { tmp, .. } => tmp.flush(),
            FileSink::Stream(w) => w.flush(),
        };
        r.map_err(|e| if e.kind() == std::io::ErrorKind::BrokenPipe { e } else { self.named(e) })
    }
}

/// An 8-bit RGB image (`rgb`: rows top to bottom, 3 bytes a pixel, as plotters' bitmap
/// backend draws it) as PNG bytes. Errors name `what`.
pub fn encode_png(width: u32, height: u32, rgb: &[u8], what: &str) -> anyhow::Result<Vec<u8>> {
    if rgb.len() != width as usize * height as usize * 3 {
        anyhow::bail!("internal error: {what}: RGB buffer of {} bytes does not match {width}x{height}", rgb.len());
    }
    let mut out = Vec::new();
    {
        let mut enc = png::Encoder::new(&mut out, width, height);
        enc.set_color(png::ColorType::Rgb);
        enc.set_depth(png::BitDepth::Eight);
        let mut w = enc.write_header().map_err(|e| anyhow::anyhow!("encoding {what} as PNG: {e}"))?;
        w.write_image_data(rgb).map_err(|e| anyhow::anyhow!("encoding {what} as PNG: {e}"))?;
    }
    Ok(out)
}

/// Decodes PNG bytes of 8-bit RGB (what [`encode_png`] writes) to (width, height, rgb).
pub fn decode_png(bytes: &[u8]) -> anyhow::Result<(u32, u32, Vec<u8>)> {
    let mut reader = png::Decoder::new(std::io::Cursor::new(bytes)).read_info()?;
    let mut buf = vec![0; reader.output_buffer_size()];
    let info = reader.next_frame(&mut buf)?;
    anyhow::ensure!(
        info.color_type == png::ColorType::Rgb && info.bit_depth == png::BitDepth::Eight,
        "not 8-bit RGB: {:?} {:?}",
        info.color_type,
        info.bit_depth
    );
    buf.truncate(info.buffer_size());
    Ok((info.width, info.height, buf))
}

/// Gives the new file the old file's permissions, or rw-r--r-- for a new one (the
/// temporary is created rw-------).
fn set_mode(tmp: &tempfile::NamedTempFile, target: &Path) {
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt;
        let mode = std::fs::metadata(target).map(|m| m.permissions().mode()).unwrap_or(0o644);
        let _ = tmp.as_file().set_permissions(std::fs::Permissions::from_mode(mode));
    }
    #[cfg(not(unix))]
    let _ = (tmp, target);
}

/// Removes temporary files this program left in `dir` (after a kill). Call it only while
/// holding the folder's lock, so that no live run's temporary is removed.
pub fn remove_stale_temporaries(dir: &Path) -> std::io::Result<usize> {
    let mut n = 0;
    for e in std::fs::read_dir(dir)? {
        let e = e?;
        let name = e.file_name().to_string_lossy().to_string();
        if name.starts_with(TEMP_PREFIX) && name.ends_with(TEMP_SUFFIX) && e.file_type()?.is_file() {
            std::fs::remove_file(e.path())?;
            n += 1;
        }
    }
    Ok(n)
}

/// Whether the test hooks below are live: only in a program that turns them on
/// ([`enable_test_hooks`]: `examples/hooked.rs`, the binary the hardening tests run for
/// them), never in the shipped `bogieopt`, where a stray variable must not abort a run.
static TEST_HOOKS: std::sync::atomic::AtomicBool = std::sync::atomic::AtomicBool::new(false);

/// Turns the test hooks (`BOGIEOPT_TEST_ABORT_AFTER`, `BOGIEOPT_TEST_FAIL_WRITE`) on for
/// this process.
pub fn enable_test_hooks() {
    TEST_HOOKS.store(true, std::sync::atomic::Ordering::Relaxed);
}

fn test_hooks_on() -> bool {
    TEST_HOOKS.load(std::sync::atomic::Ordering::Relaxed)
}

/// Test hook: `BOGIEOPT_TEST_ABORT_AFTER=NAME[#K]` aborts the process right after the K-th
/// (default first) write of a file called NAME (`NAME.tmp`: after its temporary is written,
/// before the rename), as a kill at that moment would. Used by `tests/` only.
fn test_hook(written: &Path) {
    static COUNTS: Mutex<Option<HashMap<String, usize>>> = Mutex::new(None);
    if !test_hooks_on() {
        return;
    }
    let Ok(spec) = std::env::var("BOGIEOPT_TEST_ABORT_AFTER") else { return };
    let (name, k) = match spec.rsplit_once('#') {
        Some((n, k)) => (n.to_string(), k.parse::<usize>().unwrap_or(1)),
        None => (spec.clone(), 1),
    };
    let file = written.file_name().map(|n| n.to_string_lossy().to_string()).unwrap_or_default();
    // A temporary's name is `.bogieopt-NAME.PID-HOST.RANDOM.tmp`; it counts as `NAME.tmp`.
    let file = match file.strip_prefix(TEMP_PREFIX).and_then(|f| f.strip_suffix(TEMP_SUFFIX)) {
        Some(inner) => {
            let name = inner.rsplit_once('.').and_then(|(a, _)| a.rsplit_once('.')).map(|(a, _)| a);
            format!("{}.tmp", name.unwrap_or(inner))
        }
        None => file,
    };
    if file != name {
        return;
    }
    let mut guard = COUNTS.lock().unwrap_or_else(|e| e.into_inner());
    let c = guard.get_or_insert_with(HashMap::new).entry(file).or_insert(0);
    *c += 1;
    if *c == k {
        eprintln!("test hook: aborting after writing {}", written.display());
        std::process::abort();
    }
}

/// Test hook: `BOGIEOPT_TEST_FAIL_WRITE=NAME#rows` makes the streamed writes of a file
/// called NAME fail as on a full disk while its rows are written (plain `NAME` fails at
/// the commit instead, below).
fn test_fail_hook_on_write(target: &Path) -> std::io::Result<()> {
    if !test_hooks_on() {
        return Ok(());
    }
    let Ok(spec) = std::env::var("BOGIEOPT_TEST_FAIL_WRITE") else { return Ok(()) };
    let Some(name) = spec.strip_suffix("#rows") else { return Ok(()) };
    if target.file_name().is_some_and(|f| f.to_string_lossy() == name) {
        return Err(std::io::Error::new(std::io::ErrorKind::StorageFull, "No space left on device (test hook)"));
    }
    Ok(())
}

/// Test hook: `BOGIEOPT_TEST_FAIL_WRITE=NAME` makes the write of a file called NAME fail as
/// on a full disk, after its temporary was created.
fn test_fail_hook(target: &Path) -> std::io::Result<()> {
    if !test_hooks_on() {
        return Ok(());
    }
    let Ok(name) = std::env::var("BOGIEOPT_TEST_FAIL_WRITE") else { return Ok(()) };
    if target.file_name().is_some_and(|f| f.to_string_lossy() == name) {
        return Err(std::io::Error::new(std::io::ErrorKind::StorageFull, "No space left on device (test hook)"));
    }
    Ok(())
}

/// The largest profile file read (bytes): a profile of a few thousand points is some
/// 100 kB; anything over this is not a profile (`/dev/zero`, a wrong file).
pub const PROFILE_BYTES_MAX: u64 = 16 << 20;
/// The largest parameter file (`--config`) read: a few kB is usual.
pub const CONFIG_BYTES_MAX: u64 = 16 << 20;
/// The largest `optimize` checkpoint read: the largest population's fronts, history and
/// optimiser state over five scenarios take some tens of MB.
pub const CHECKPOINT_BYTES_MAX: u64 = 256 << 20;
/// The largest `batch --input` read: some 5 million rows of candidates (split a larger
/// batch into several files, or into shards of a study).
pub const BATCH_BYTES_MAX: u64 = 256 << 20;
/// The largest study file `merge` reads: about 10 million rows.
pub const STUDY_BYTES_MAX: u64 = 1 << 30;

/// Reads the text file `path`, refusing one longer than `max` bytes (a device such as
/// `/dev/zero` or a wrong file would otherwise fill the memory), naming the limit.
pub fn read_to_string_capped(path: &Path, max: u64) -> std::io::Result<String> {
    use std::io::Read;
    let f = std::fs::File::open(path)?;
    let mut buf = Vec::new();
    f.take(max + 1).read_to_end(&mut buf)?;
    if buf.len() as u64 > max {
        return Err(std::io::Error::new(
            std::io::ErrorKind::InvalidData,
            format!("longer than {max} bytes, which no file of this kind is"),
        ));
    }
    String::from_utf8(buf)
        .map_err(|e| std::io::Error::new(std::io::ErrorKind::InvalidData, format!("not UTF-8 text: {e}")))
}

thread_local! {
    /// Standard output of this thread while [`capture_stdout`] runs (the Python package
    /// runs commands in-process and takes their output as a string).
    static CAPTURE: std::cell::RefCell<Option<String>> = const { std::cell::RefCell::new(None) };
    /// The first error writing standard output (not a closed pipe), reported by the caller.
    static OUT_ERROR: std::cell::RefCell<Option<String>> = const { std::cell::RefCell::new(None) };
}

/// Runs `f` with this thread's standard output ([`print_stdout`], [`out!`](crate::out)
/// and [`outln!`](crate::outln)) collected into a string instead of written.
pub fn capture_stdout<R>(f: impl FnOnce() -> R) -> (R, String) {
    let old = CAPTURE.with(|c| c.borrow_mut().replace(String::new()));
    let r = f();
    let text = CAPTURE.with(|c| std::mem::replace(&mut *c.borrow_mut(), old)).unwrap_or_default();
    (r, text)
}

/// Prints `text` on standard output; a closed pipe (`| head -1`) ends the output quietly
/// instead of panicking. Another failure (a full disk behind `> file`, `/dev/full`) is an error.
pub fn print_stdout(text: &str) -> anyhow::Result<()> {
    if CAPTURE.with(|c| c.borrow_mut().as_mut().map(|s| s.push_str(text)).is_some()) {
        return Ok(());
    }
    let mut out = std::io::stdout().lock();
    match out.write_all(text.as_bytes()).and_then(|_| out.flush()) {
        Err(e) if e.kind() != std::io::ErrorKind::BrokenPipe => {
            Err(anyhow::anyhow!("cannot write standard output: {e}"))
        }
        _ => Ok(()),
    }
}

/// [`print_stdout`] for the `out!`/`outln!` macros: an error is kept for
/// [`take_stdout_error`] (the command line reports it when the command ends).
pub fn write_out(text: &str) {
    if let Err(e) = print_stdout(text) {
        OUT_ERROR.with(|o| {
            o.borrow_mut().get_or_insert_with(|| e.to_string());
        });
    }
}

/// The first error of [`write_out`] on this thread since the last call.
pub fn take_stdout_error() -> Option<String> {
    OUT_ERROR.with(|o| o.borrow_mut().take())
}

/// `eprintln!` that never panics: a standard error that cannot be written (`2>/dev/full`,
/// a closed pipe) loses the message instead of aborting the command.
#[macro_export]
macro_rules! errln {
    ($($t:tt)*) => {{
        use std::io::Write as _;
        let _ = writeln!(std::io::stderr(), $($t)*);
    }};
}

/// `eprint!` that never panics (see [`errln!`](crate::errln)).
#[macro_export]
macro_rules! err {
    ($($t:tt)*) => {{
        use std::io::Write as _;
        let _ = write!(std::io::stderr(), $($t)*);
    }};
}

/// `print!` through [`write_out`]: no panic on a closed pipe, capturable.
#[macro_export]
macro_rules! out {
    ($($t:tt)*) => { $crate::io::write_out(&format!($($t)*)) };
}

/// `println!` through [`write_out`].
#[macro_export]
macro_rules! outln {
    () => { $crate::io::write_out("\n") };
    ($($t:tt)*) => { $crate::io::write_out(&format!("{}\n", format_args!($($t)*))) };
}

#[cfg(all(test, unix))]
mod tests {
    use super::*;

    /// Issue 11.4: the old temporary name `.NAME.PID.tmp` was predictable and opened through
    /// symlinks, so a link planted there made the tool overwrite the link's target. Links
    /// planted at that name, and at the new prefix with this process's id, must leave their
    /// target untouched, while the output itself is written.
    #[test]
    fn a_planted_link_at_a_predictable_temporary_name_is_not_followed() {
        let dir = tempfile::tempdir().unwrap();
        let victim = dir.path().join("victim.txt");
        std::fs::write(&victim, "precious").unwrap();
        let out = dir.path().join("results.csv");
        let pid = std::process::id();
        for planted in [format!(".results.csv.{pid}.tmp"), format!("{TEMP_PREFIX}results.csv.{pid}{TEMP_SUFFIX}")] {
            std::os::unix::fs::symlink(&victim, dir.path().join(planted)).unwrap();
        }
        write_atomic(&out, b"scenario,cx\n").unwrap();
        assert_eq!(std::fs::read_to_string(&victim).unwrap(), "precious");
        assert_eq!(std::fs::read_to_string(&out).unwrap(), "scenario,cx\n");
        assert!(!std::fs::symlink_metadata(&out).unwrap().file_type().is_symlink());
    }

    /// Issue 21: a killed run's temporary stayed forever. The next write of the same file
    /// removes the temporaries of dead processes on this machine, and keeps a live
    /// process's, another machine's, another file's and a planted link.
    #[test]
    fn a_write_removes_the_temporaries_that_dead_runs_left() {
        let dir = tempfile::tempdir().unwrap();
        let out = dir.path().join("out.csv");
        let host = host_tag();
        let me = std::process::id();
        // No process has id 4e9 (Linux's pid_max is at most 2^22).
        let dead = format!(".bogieopt-out.csv.4000000000-{host}.AbCdEfGh.tmp");
        let kept = [
            format!(".bogieopt-out.csv.{me}-{host}.AbCdEfGh.tmp"),
            format!(".bogieopt-out.csv.4000000000-{host}x.AbCdEfGh.tmp"),
            format!(".bogieopt-out.csv.x.4000000000-{host}.AbCdEfGh.tmp"),
            format!(".bogieopt-other.csv.4000000000-{host}.AbCdEfGh.tmp"),
        ];
        std::fs::write(dir.path().join(&dead), "half").unwrap();
        for k in &kept {
            std::fs::write(dir.path().join(k), "live").unwrap();
        }
        let victim = dir.path().join("victim");
        std::fs::write(&victim, "precious").unwrap();
        let link = format!(".bogieopt-out.csv.4000000001-{host}.AbCdEfGh.tmp");
        std::os::unix::fs::symlink(&victim, dir.path().join(&link)).unwrap();
        write_atomic(&out, b"rows\n").unwrap();
        assert!(!dir.path().join(&dead).exists(), "the dead run's temporary is removed");
        for k in &kept {
            assert!(dir.path().join(k).exists(), "{k} is kept");
        }
        assert!(std::fs::symlink_metadata(dir.path().join(&link)).is_ok(), "a link is never removed");
        assert_eq!(std::fs::read_to_string(&victim).unwrap(), "precious");
        assert_eq!(std::fs::read_to_string(&out).unwrap(), "rows\n");
        // What this program's own temporaries are called: the stem, pid and host.
        let t = temp_in(&out).unwrap();
        let name = t.path().file_name().unwrap().to_string_lossy().to_string();
        assert!(name.starts_with(&format!(".bogieopt-out.csv.{me}-{host}.")) && name.ends_with(".tmp"), "{name}");
    }
}
