//! Files written whole or not at all: a temporary next to the target and a rename; PNG images.

use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};
use std::sync::{Arc, Mutex, PoisonError};

use image::ImageEncoder;
use image::RgbaImage;
use image::codecs::png::{CompressionType, FilterType, PngEncoder};

use super::error::{OutputError, encode_err, io_err};
use super::interrupt::pending;

/// Creates `dir` if needed and proves it is writable (a file is created and removed).
pub fn check_dir_writable(dir: &Path) -> Result<(), OutputError> {
    let fail = |source| OutputError::OutDirNotWritable {
        path: dir.to_path_buf(),
        source,
    };
    std::fs::create_dir_all(dir).map_err(fail)?;
    let (probe, mut f) = TempFile::create(&dir.join(".pivot-write-test")).map_err(fail)?;
    let r = f.write_all(b"ok").and_then(|_| f.sync_all());
    drop((f, probe));
    r.map_err(fail)
}

/// A temporary name in the same directory as `path`, with the same extension.
fn temp_path(path: &Path) -> PathBuf {
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_else(|| "out".into());
    path.with_file_name(format!(".{name}.{}.tmp", std::process::id()))
}

/// A temporary file next to its target: renamed onto it by [`TempFile::commit`], removed when
/// dropped uncommitted or when the process is interrupted.
pub struct TempFile {
    pub(crate) tmp: PathBuf,
    pub(crate) path: PathBuf,
    committed: bool,
}

impl TempFile {
    /// Creates the temporary file for `path` (registered before it exists).
    pub fn create(path: &Path) -> std::io::Result<(TempFile, File)> {
        let temp = TempFile::reserve(path);
        let file = {
            let _held = pending();
            File::create(&temp.tmp)?
        };
        Ok((temp, file))
    }

    /// Registers the temporary name for `path` without creating it (an encoder will).
    pub(crate) fn reserve(path: &Path) -> TempFile {
        let tmp = temp_path(path);
        pending().files.push(tmp.clone());
        TempFile {
            tmp,
            path: path.to_path_buf(),
            committed: false,
        }
    }

    pub fn tmp(&self) -> &Path {
        &self.tmp
    }

    /// Renames the temporary onto the target; on failure the temporary is removed.
    pub fn commit(mut self) -> std::io::Result<()> {
        let mut held = pending();
        let renamed = std::fs::rename(&self.tmp, &self.path);
        if renamed.is_err() {
            let _ = std::fs::remove_file(&self.tmp);
        }
        held.files.retain(|f| f != &self.tmp);
        self.committed = true;
        renamed
    }
}

impl Drop for TempFile {
    fn drop(&mut self) {
        if !self.committed {
            let mut held = pending();
            let _ = std::fs::remove_file(&self.tmp);
            held.files.retain(|f| f != &self.tmp);
        }
    }
}

/// Writes `path` whole or not at all: through a temporary file in the same folder and a rename.
/// A target that exists and is not a regular file (`/dev/full`, a pipe) is written directly.
pub fn write_atomic(
    path: &Path,
    write: impl FnOnce(&mut dyn Write) -> std::io::Result<()>,
) -> std::io::Result<()> {
    let special = std::fs::metadata(path).is_ok_and(|m| !m.is_file());
    if special {
        let mut w = BufWriter::new(std::fs::OpenOptions::new().write(true).open(path)?);
        write(&mut w)?;
        return w.flush();
    }
    let (temp, file) = TempFile::create(path)?;
    let mut w = BufWriter::new(file);
    write(&mut w)?;
    w.into_inner().map_err(|e| e.into_error())?.sync_all()?;
    temp.commit()
}

/// A writer that keeps its first error, for encoders that flush when dropped and drop the error.
pub(crate) struct Latch<W> {
    pub(crate) inner: W,
    pub(crate) error: Arc<Mutex<Option<std::io::Error>>>,
}

impl<W: Write> Latch<W> {
    fn keep<T>(&mut self, r: std::io::Result<T>) -> std::io::Result<T> {
        if let Err(e) = &r {
            let mut slot = self.error.lock().unwrap_or_else(PoisonError::into_inner);
            slot.get_or_insert_with(|| std::io::Error::new(e.kind(), e.to_string()));
        }
        r
    }
}

impl<W: Write> Write for Latch<W> {
    fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
        let r = self.inner.write(buf);
        self.keep(r)
    }

    fn flush(&mut self) -> std::io::Result<()> {
        let r = self.inner.flush();
        self.keep(r)
    }
}

fn encode_png(img: &RgbaImage, w: impl Write, fast: bool) -> image::ImageResult<()> {
    let (c, f) = if fast {
        (CompressionType::Fast, FilterType::Sub)
    } else {
        (CompressionType::Default, FilterType::Adaptive)
    };
    PngEncoder::new_with_quality(w, c, f).write_image(
        img.as_raw(),
        img.width(),
        img.height(),
        image::ExtendedColorType::Rgba8,
    )
}

/// Writes `img` as PNG to `path` atomically: a temporary file in the same directory, then a
/// rename, so that an interrupted run never leaves a truncated PNG.
pub fn write_png_atomic(img: &RgbaImage, path: &Path, fast: bool) -> Result<(), OutputError> {
    let (temp, f) = TempFile::create(path).map_err(|e| io_err(path, e))?;
    let mut w = BufWriter::with_capacity(1 << 20, f);
    encode_png(img, &mut w, fast).map_err(|e| encode_err(path, e))?;
    w.into_inner().map_err(|e| io_err(path, e.into_error()))?;
    temp.commit().map_err(|e| io_err(path, e))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A disk that fills up after `room` bytes.
    struct Full {
        room: usize,
    }

    impl Write for Full {
        fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
            if self.room == 0 {
                return Err(std::io::Error::from(std::io::ErrorKind::StorageFull));
            }
            let n = buf.len().min(self.room);
            self.room -= n;
            Ok(n)
        }

        fn flush(&mut self) -> std::io::Result<()> {
            Ok(())
        }
    }

    fn folder(label: &str) -> PathBuf {
        let dir = std::env::temp_dir().join(format!("pivot-output-{label}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        dir
    }

    fn names(dir: &Path) -> Vec<String> {
        let mut v: Vec<String> = std::fs::read_dir(dir)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        v.sort();
        v
    }

    #[test]
    fn a_write_that_fails_midway_leaves_the_older_file_and_no_temporary() {
        let dir = folder("fails");
        let path = dir.join("series.csv");
        std::fs::write(&path, "older").unwrap();
        let r = write_atomic(&path, |w| {
            w.write_all(b"t,x\n")?;
            // Half of the rows reach the disk, then it is full.
            let mut disk = Full { room: 1000 };
            disk.write_all(&[b'1'; 4000])
        });
        assert_eq!(r.unwrap_err().kind(), std::io::ErrorKind::StorageFull);
        assert_eq!(names(&dir), ["series.csv"]);
        assert_eq!(std::fs::read_to_string(&path).unwrap(), "older");
        assert!(!pending().files.iter().any(|f| f.starts_with(&dir)));
    }

    #[test]
    fn a_write_that_succeeds_replaces_the_file_whole() {
        let dir = folder("succeeds");
        let path = dir.join("series.json");
        std::fs::write(&path, "older").unwrap();
        write_atomic(&path, |w| w.write_all(b"{\"t\": [0, 1]}")).unwrap();
        assert_eq!(names(&dir), ["series.json"]);
        assert_eq!(std::fs::read_to_string(&path).unwrap(), "{\"t\": [0, 1]}");
    }

    #[test]
    fn a_png_encoder_on_a_full_disk_reports_the_write() {
        let img = RgbaImage::from_pixel(64, 64, image::Rgba([10, 20, 30, 255]));
        let mut whole = Vec::new();
        encode_png(&img, &mut whole, false).unwrap();
        let err = encode_png(
            &img,
            Full {
                room: whole.len() / 2,
            },
            false,
        )
        .unwrap_err();
        let err = encode_err(Path::new("out/frame_0007.png"), err);
        assert!(matches!(&err, OutputError::Io { path, .. } if path.ends_with("frame_0007.png")));
        assert!(
            err.to_string()
                .starts_with("could not write out/frame_0007.png: "),
            "{err}"
        );
    }

    #[test]
    fn the_latch_keeps_the_first_error_an_encoder_drops() {
        let error = Arc::new(Mutex::new(None));
        let latch = Latch {
            inner: Full { room: 10 },
            error: Arc::clone(&error),
        };
        let mut w = BufWriter::new(latch);
        w.write_all(&[0; 100]).unwrap(); // buffered: no error yet
        drop(w); // the flush on drop fails and its error is dropped, but kept by the latch
        let kept = error.lock().unwrap().take().expect("the error was kept");
        assert_eq!(kept.kind(), std::io::ErrorKind::StorageFull);
    }

    #[test]
    fn a_png_into_a_missing_folder_names_the_file_and_leaves_nothing() {
        let dir = folder("missing");
        let path = dir.join("no-such-folder").join("still.png");
        let img = RgbaImage::new(16, 16);
        let err = write_png_atomic(&img, &path, true).unwrap_err();
        assert!(
            err.to_string().contains("no-such-folder/still.png"),
            "{err}"
        );
        assert_eq!(names(&dir), Vec::<String>::new());
    }

    #[test]
    fn a_device_target_is_written_in_place_and_its_error_is_the_disks() {
        let full = Path::new("/dev/full");
        if !full.exists() {
            return; // not every system has one
        }
        let r = write_atomic(full, |w| w.write_all(&[b'x'; 1 << 16]));
        assert_eq!(r.unwrap_err().kind(), std::io::ErrorKind::StorageFull);
        assert!(!names(Path::new("/dev")).iter().any(|n| n.contains(".full")));
    }
}
