//! Output files, written atomically: into a temporary file in the same
//! directory, then renamed over the destination, so a failed or interrupted
//! run never leaves a partial file behind.

use std::fs;
use std::io::Write;
use std::path::{Path, PathBuf};

use embedded_graphics::pixelcolor::Rgb888;
use embedded_graphics::prelude::PixelColor;
use embedded_graphics_simulator::{OutputSettingsBuilder, SimulatorDisplay};

use crate::Error;

/// Writes `bytes` to `path` atomically (see the module documentation).
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), Error> {
    let shown = path.display();
    let name = path
        .file_name()
        .ok_or_else(|| Error::input(format!("cannot write {shown}: not a file name")))?;
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
        _ => PathBuf::from("."),
    };
    let temp = dir.join(format!(
        ".{}.{}.tmp",
        name.to_string_lossy(),
        std::process::id()
    ));
    let result = fs::File::create(&temp)
        .and_then(|mut f| {
            f.write_all(bytes)?;
            f.sync_all()
        })
        .and_then(|()| fs::rename(&temp, path));
    result.map_err(|e| {
        // Best effort: the temporary file may not exist.
        let _ = fs::remove_file(&temp);
        Error::input(format!("cannot write {shown}: {e}"))
    })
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

/// Saves `display` as a PNG at `path`, atomically.
pub fn save_png<C>(display: &SimulatorDisplay<C>, scale: u32, path: &Path) -> Result<(), Error>
where
    C: PixelColor + Into<Rgb888>,
{
    write_atomic(path, &png_bytes(display, scale)?)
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
}
