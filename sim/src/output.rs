//! Output files, checked before anything is rendered and written as one
//! transaction, so a run never harms a file:
//!
//! - [`Outputs::prepare`] checks every destination before the caller
//!   renders: a new path, or an existing regular file, in an existing
//!   directory that a file can be created in. A symbolic link is followed
//!   and its final target written (the link itself stays); a dangling link,
//!   a directory, a device, a FIFO, a socket or any other non-regular file
//!   is refused. Two destinations that are the same file, or a destination
//!   that is one of the run's input files, are refused.
//! - [`Outputs::write`] writes each file's bytes into a temporary file in
//!   the destination's directory (named `.gsPID-K.tmp`, short, so that any
//!   legal destination name works) and syncs it.
//! - [`Outputs::commit`] renames the temporary files over their
//!   destinations. A failure before the renames removes every temporary
//!   file and leaves every destination as it was; a failed rename (which
//!   within one directory needs a concurrent change of it) puts back the
//!   files the run had already replaced (kept as hard links until the end)
//!   and removes the ones it created.
//! - [`Interrupts`] turns SIGINT and SIGTERM into a flag the command line
//!   polls between frames and between files; dropping an [`Outputs`] (as
//!   the process does on an interrupt or an error) removes its temporary
//!   files, so an interrupted run leaves no partial file.

use std::fs;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};

use embedded_graphics::pixelcolor::Rgb888;
use embedded_graphics::prelude::PixelColor;
use embedded_graphics_simulator::{OutputSettingsBuilder, SimulatorDisplay};

use crate::Error;

/// A counter that makes the temporary names of one process distinct.
static TEMP_COUNTER: AtomicUsize = AtomicUsize::new(0);

/// A short temporary name in `dir`, unique within this process.
fn temp_path(dir: &Path) -> PathBuf {
    let k = TEMP_COUNTER.fetch_add(1, Ordering::Relaxed);
    dir.join(format!(".gs{}-{k}.tmp", std::process::id()))
}

/// What a non-regular file is, for messages.
fn kind(meta: &fs::Metadata) -> &'static str {
    let t = meta.file_type();
    if t.is_dir() {
        return "a directory";
    }
    #[cfg(unix)]
    {
        use std::os::unix::fs::FileTypeExt;
        if t.is_char_device() {
            return "a character device";
        }
        if t.is_block_device() {
            return "a block device";
        }
        if t.is_fifo() {
            return "a FIFO";
        }
        if t.is_socket() {
            return "a socket";
        }
    }
    "not a regular file"
}

/// The identity of an existing file (device and inode on Unix).
#[cfg(unix)]
fn identity(meta: &fs::Metadata) -> Option<(u64, u64)> {
    use std::os::unix::fs::MetadataExt;
    Some((meta.dev(), meta.ino()))
}

#[cfg(not(unix))]
fn identity(_meta: &fs::Metadata) -> Option<(u64, u64)> {
    None
}

/// A checked destination.
#[derive(Debug)]
struct Destination {
    /// The path as given, for messages.
    shown: PathBuf,
    /// Where the file is renamed to: the path, or a symbolic link's final
    /// target.
    target: PathBuf,
    /// The canonical path of the target (its directory canonicalised).
    canonical: PathBuf,
    /// The existing file's identity, if it exists.
    identity: Option<(u64, u64)>,
    /// Whether the target existed before the run.
    existed: bool,
    /// The temporary file, once written.
    temp: Option<PathBuf>,
}

/// Checks one destination (see the module documentation).
fn check(path: &Path) -> Result<Destination, Error> {
    let shown = path.display();
    let refuse = |why: String| Error::input(format!("cannot write {shown}: {why}"));
    let (target, meta) = match fs::symlink_metadata(path) {
        Ok(m) if m.file_type().is_symlink() => {
            let target = fs::canonicalize(path).map_err(|_| {
                refuse("it is a symbolic link to a file that does not exist".into())
            })?;
            let meta = fs::metadata(&target).map_err(|e| refuse(e.to_string()))?;
            (target, Some(meta))
        }
        Ok(m) => (path.to_path_buf(), Some(m)),
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => (path.to_path_buf(), None),
        Err(e) => return Err(refuse(e.to_string())),
    };
    if let Some(m) = &meta
        && !m.file_type().is_file()
    {
        return Err(refuse(format!("it is {}, not a regular file", kind(m))));
    }
    let name = target
        .file_name()
        .filter(|n| !n.is_empty())
        .ok_or_else(|| refuse("not a file name".into()))?
        .to_os_string();
    let dir = match target.parent() {
        Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
        _ => PathBuf::from("."),
    };
    let canonical_dir = match fs::metadata(&dir) {
        Ok(m) if m.is_dir() => fs::canonicalize(&dir).map_err(|e| refuse(e.to_string()))?,
        Ok(_) => return Err(refuse(format!("{} is not a directory", dir.display()))),
        Err(_) => return Err(refuse(format!("no such directory {}", dir.display()))),
    };
    // A file can be created there: try it now, before any rendering.
    let probe = temp_path(&dir);
    fs::OpenOptions::new()
        .write(true)
        .create_new(true)
        .open(&probe)
        .map_err(|e| refuse(e.to_string()))?;
    let _ = fs::remove_file(&probe);
    Ok(Destination {
        shown: path.to_path_buf(),
        target,
        canonical: canonical_dir.join(name),
        identity: meta.as_ref().and_then(identity),
        existed: meta.is_some(),
        temp: None,
    })
}

/// The output files of one run (see the module documentation).
#[derive(Debug)]
pub struct Outputs {
    files: Vec<Destination>,
}

impl Outputs {
    /// Checks `destinations` (each must be writable and distinct) against
    /// each other and against `inputs` (files the run reads), before
    /// anything is rendered or written.
    pub fn prepare(destinations: &[&Path], inputs: &[&Path]) -> Result<Self, Error> {
        let mut files: Vec<Destination> = Vec::with_capacity(destinations.len());
        for path in destinations {
            let d = check(path)?;
            if let Some(other) = files.iter().find(|o| same(o, &d)) {
                return Err(Error::input(format!(
                    "{} and {} are the same file: give each output its own name",
                    other.shown.display(),
                    d.shown.display()
                )));
            }
            for input in inputs {
                let meta = fs::metadata(input).ok();
                let canonical = fs::canonicalize(input).ok();
                let identical = canonical.as_ref() == Some(&d.canonical)
                    || (d.identity.is_some() && meta.as_ref().and_then(identity) == d.identity);
                if identical {
                    return Err(Error::input(format!(
                        "cannot write {}: it is the input file {}",
                        d.shown.display(),
                        input.display()
                    )));
                }
            }
            files.push(d);
        }
        Ok(Self { files })
    }

    /// Writes the bytes of destination `index` (in the order given to
    /// [`Self::prepare`]) into its temporary file.
    pub fn write(&mut self, index: usize, bytes: &[u8]) -> Result<(), Error> {
        let d = &mut self.files[index];
        let temp = temp_path(&dir_of(&d.target));
        let result = fs::OpenOptions::new()
            .write(true)
            .create_new(true)
            .open(&temp)
            .and_then(|mut f| {
                d.temp = Some(temp.clone());
                f.write_all(bytes)?;
                f.sync_all()
            });
        result.map_err(|e| Error::input(format!("cannot write {}: {e}", d.shown.display())))
    }

    /// Renames every written file over its destination and returns the
    /// destinations as given. An existing destination is first kept as a
    /// hard link beside it, so that a failed rename puts back every file the
    /// run had already replaced (and removes the ones it created).
    pub fn commit(mut self) -> Result<Vec<PathBuf>, Error> {
        if let Some(d) = self.files.iter().find(|d| d.temp.is_none()) {
            return Err(Error::Internal(format!(
                "{} was never written",
                d.shown.display()
            )));
        }
        let mut backups: Vec<Option<PathBuf>> = Vec::with_capacity(self.files.len());
        for d in &self.files {
            let backup = d.existed.then(|| temp_path(&dir_of(&d.target)));
            let kept = backup.filter(|b| fs::hard_link(&d.target, b).is_ok());
            backups.push(kept);
        }
        let mut failure = None;
        let mut renamed = 0;
        for d in &mut self.files {
            let temp = d.temp.take().unwrap_or_default();
            if let Err(e) = fs::rename(&temp, &d.target) {
                d.temp = Some(temp);
                failure = Some(format!("cannot write {}: {e}", d.shown.display()));
                break;
            }
            renamed += 1;
        }
        if let Some(message) = failure {
            // Undo: put back what was replaced, remove what was created.
            for (d, backup) in self.files[..renamed].iter().zip(&backups) {
                match backup {
                    Some(b) => {
                        let _ = fs::rename(b, &d.target);
                    }
                    None if !d.existed => {
                        let _ = fs::remove_file(&d.target);
                    }
                    None => {}
                }
            }
            for b in backups[renamed..].iter().flatten() {
                let _ = fs::remove_file(b);
            }
            return Err(Error::input(message));
        }
        for b in backups.iter().flatten() {
            let _ = fs::remove_file(b);
        }
        Ok(self.files.iter().map(|d| d.shown.clone()).collect())
    }
}

/// The directory a file is in (`.` for a bare name).
fn dir_of(path: &Path) -> PathBuf {
    match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
        _ => PathBuf::from("."),
    }
}

impl Drop for Outputs {
    fn drop(&mut self) {
        for d in &mut self.files {
            if let Some(temp) = d.temp.take() {
                let _ = fs::remove_file(temp);
            }
        }
    }
}

/// Whether two destinations are the same file.
fn same(a: &Destination, b: &Destination) -> bool {
    a.canonical == b.canonical || (a.identity.is_some() && a.identity == b.identity)
}

/// SIGINT and SIGTERM as flags, polled by the command line (see the module
/// documentation). Not used by the live window, which SDL handles.
#[derive(Clone, Debug)]
pub struct Interrupts {
    int: Arc<AtomicBool>,
    term: Arc<AtomicBool>,
}

impl Interrupts {
    /// Replaces the default action of SIGINT and SIGTERM (termination) by
    /// setting a flag.
    pub fn install() -> Result<Self, Error> {
        let int = Arc::new(AtomicBool::new(false));
        let term = Arc::new(AtomicBool::new(false));
        #[cfg(unix)]
        {
            use signal_hook::consts::{SIGINT, SIGTERM};
            let fail = |e: std::io::Error| Error::Internal(format!("signal handler: {e}"));
            signal_hook::flag::register(SIGINT, Arc::clone(&int)).map_err(fail)?;
            signal_hook::flag::register(SIGTERM, Arc::clone(&term)).map_err(fail)?;
        }
        Ok(Self { int, term })
    }

    /// The exit status for the signal received so far (130 for SIGINT, 143
    /// for SIGTERM), if any.
    pub fn received(&self) -> Option<u8> {
        if self.int.load(Ordering::Relaxed) {
            Some(130)
        } else if self.term.load(Ordering::Relaxed) {
            Some(143)
        } else {
            None
        }
    }
}

/// The PNG encoding of `display`, each pixel enlarged `scale` times.
pub fn png_bytes<C>(display: &SimulatorDisplay<C>, scale: u32) -> Result<Vec<u8>, Error>
where
    C: PixelColor + Into<Rgb888>,
{
    let settings = OutputSettingsBuilder::new().scale(scale).build();
    let image = display.to_rgb_output_image(&settings);
    let mut bytes = Vec::new();
    image
        .as_image_buffer()
        .write_to(
            &mut std::io::Cursor::new(&mut bytes),
            image::ImageFormat::Png,
        )
        .map_err(|e| Error::Internal(format!("PNG encoding failed: {e}")))?;
    Ok(bytes)
}

/// Writes `bytes` to `path` as a one-file [`Outputs`] transaction.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), Error> {
    let mut outputs = Outputs::prepare(&[path], &[])?;
    outputs.write(0, bytes)?;
    outputs.commit().map(drop)
}

/// Where `--compare` writes the difference image for `--out FILE.png`:
/// `FILE.diff.png`.
pub fn diff_path(out: &Path) -> PathBuf {
    let stem = match out.extension() {
        Some(ext) if ext.eq_ignore_ascii_case("png") => out.with_extension(""),
        _ => out.to_path_buf(),
    };
    let mut name = stem.into_os_string();
    name.push(".diff.png");
    PathBuf::from(name)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn diff_paths() {
        assert_eq!(diff_path(Path::new("a/b.png")), Path::new("a/b.diff.png"));
        assert_eq!(diff_path(Path::new("b.PNG")), Path::new("b.diff.png"));
        assert_eq!(diff_path(Path::new("b")), Path::new("b.diff.png"));
    }

    #[test]
    fn atomic_write_leaves_nothing_on_failure() {
        let dir = std::env::temp_dir().join(format!("glisten-sim-test-{}", std::process::id()));
        fs::create_dir_all(&dir).unwrap();
        let ok = dir.join("x.txt");
        write_atomic(&ok, b"hello").unwrap();
        assert_eq!(fs::read(&ok).unwrap(), b"hello");
        let missing = dir.join("no/such/dir/x.txt");
        let e = write_atomic(&missing, b"x").unwrap_err();
        assert!(e.to_string().starts_with("cannot write"), "{e}");
        let left: Vec<_> = fs::read_dir(&dir).unwrap().collect();
        assert_eq!(left.len(), 1);
        fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn a_failed_rename_puts_back_what_the_run_replaced() {
        let dir = std::env::temp_dir().join(format!("glisten-sim-undo-{}", std::process::id()));
        let sub = dir.join("sub");
        fs::create_dir_all(&sub).unwrap();
        let (a, b, c) = (dir.join("a.png"), dir.join("new.json"), sub.join("c.json"));
        fs::write(&a, "old").unwrap();
        let mut outputs = Outputs::prepare(&[&a, &b, &c], &[]).unwrap();
        for k in 0..3 {
            outputs.write(k, b"new").unwrap();
        }
        // The last rename fails: its directory (and temporary file) is gone.
        fs::remove_dir_all(&sub).unwrap();
        let e = outputs.commit().unwrap_err();
        assert!(e.to_string().starts_with("cannot write"), "{e}");
        assert_eq!(fs::read_to_string(&a).unwrap(), "old", "a is put back");
        let mut left: Vec<String> = fs::read_dir(&dir)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        left.sort();
        assert_eq!(left, ["a.png"], "no new file, temporary file or backup");
        fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn a_dropped_transaction_removes_its_temporary_files() {
        let dir = std::env::temp_dir().join(format!("glisten-sim-drop-{}", std::process::id()));
        fs::create_dir_all(&dir).unwrap();
        let (a, b) = (dir.join("a.png"), dir.join("b.json"));
        let mut outputs = Outputs::prepare(&[&a, &b], &[]).unwrap();
        outputs.write(0, b"png").unwrap();
        assert_eq!(fs::read_dir(&dir).unwrap().count(), 1, "one temporary file");
        drop(outputs);
        assert_eq!(fs::read_dir(&dir).unwrap().count(), 0);
        fs::remove_dir_all(&dir).unwrap();
    }
}
