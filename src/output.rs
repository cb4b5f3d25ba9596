//! Image, GIF and video file output: atomic PNG writes, an animated GIF (pure Rust) and an MP4
//! through `ffmpeg`, for the renderer's sequences and stills and the viewer's screenshots.

use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::sync::{Arc, Mutex, MutexGuard, PoisonError};

use image::ImageEncoder;
use image::RgbaImage;
use image::codecs::png::{CompressionType, FilterType, PngEncoder};

/// Everything that can go wrong while writing images, GIFs and videos.
#[derive(Debug, thiserror::Error)]
pub enum OutputError {
    #[error("output directory {path} is not writable: {source}")]
    OutDirNotWritable {
        path: PathBuf,
        source: std::io::Error,
    },

    #[error("could not write {path}: {source}")]
    Io {
        path: PathBuf,
        source: std::io::Error,
    },

    #[error("could not encode {what}: {message}")]
    Encode { what: String, message: String },

    #[error(
        "writing MP4 needs `ffmpeg` on the PATH, and it was not found; install it \
         (`apt-get install -y ffmpeg`)"
    )]
    FfmpegMissing,

    #[error("ffmpeg failed: {0}")]
    Ffmpeg(String),
}

/// The files a sequence of frames goes to; each is optional.
#[derive(Clone, Copy, Debug)]
pub struct SinkSpec<'a> {
    /// Folder of `frame_0000.png` ...
    pub out_dir: Option<&'a Path>,
    pub fast_png: bool,
    /// Animated GIF, `gif_width` wide, at `gif_fps` out of the sequence's `fps`.
    pub gif: Option<&'a Path>,
    pub gif_width: u32,
    pub gif_fps: f64,
    /// MP4 through `ffmpeg`, at `fps`.
    pub mp4: Option<&'a Path>,
    pub fps: f64,
}

fn io_err(path: &Path, source: std::io::Error) -> OutputError {
    OutputError::Io {
        path: path.to_path_buf(),
        source,
    }
}

/// An encoder's error: a failed write is told as one (naming `path`), anything else as encoding.
fn encode_err(path: &Path, e: image::ImageError) -> OutputError {
    match e {
        image::ImageError::IoError(e) => io_err(path, e),
        e => OutputError::Encode {
            what: path.display().to_string(),
            message: e.to_string(),
        },
    }
}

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

/// The temporary files being written and the encoders (ffmpeg) writing them, for
/// [`abandon_and_exit`]. Every change happens under the lock, so an interrupt sees each output
/// either as a temporary (removed) or as a finished file (kept).
struct Pending {
    files: Vec<PathBuf>,
    children: Vec<u32>,
}

static PENDING: Mutex<Pending> = Mutex::new(Pending {
    files: Vec::new(),
    children: Vec::new(),
});

fn pending() -> MutexGuard<'static, Pending> {
    PENDING.lock().unwrap_or_else(PoisonError::into_inner)
}

/// A temporary file next to its target: renamed onto it by [`TempFile::commit`], removed when
/// dropped uncommitted or when the process is interrupted.
pub struct TempFile {
    tmp: PathBuf,
    path: PathBuf,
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
    fn reserve(path: &Path) -> TempFile {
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

/// Holds off [`abandon_and_exit`] while alive: what is written meanwhile (a report on standard
/// output) is written whole or, if the interrupt came first, not at all.
pub struct HoldInterrupts(#[allow(dead_code)] MutexGuard<'static, Pending>);

pub fn hold_interrupts() -> HoldInterrupts {
    HoldInterrupts(pending())
}

/// Ends the process after SIGINT or SIGTERM with `status`: kills the encoders, removes every
/// temporary file and keeps every finished one. The lock is held to the end, so no temporary is
/// created or renamed meanwhile; `_exit` skips the atexit handlers that other threads (the GPU
/// driver's) may still be using.
pub fn abandon_and_exit(status: i32) -> ! {
    let held = pending();
    for &pid in &held.children {
        // Sound: plain system calls on a child of ours that is not yet reaped.
        unsafe {
            libc::kill(pid as libc::pid_t, libc::SIGKILL);
            libc::waitpid(pid as libc::pid_t, std::ptr::null_mut(), 0);
        }
    }
    for f in &held.files {
        let _ = std::fs::remove_file(f);
    }
    // Sound: ends the process; nothing after it runs.
    unsafe { libc::_exit(status) }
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
struct Latch<W> {
    inner: W,
    error: Arc<Mutex<Option<std::io::Error>>>,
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

/// Looks for `ffmpeg` on the PATH.
pub(crate) fn find_ffmpeg() -> Option<PathBuf> {
    let path = std::env::var_os("PATH")?;
    std::env::split_paths(&path)
        .map(|d| d.join("ffmpeg"))
        .find(|p| p.is_file())
}

/// An MP4 being written by `ffmpeg` from raw frames on its stdin.
struct Mp4 {
    child: Child,
    temp: TempFile,
}

fn start_ffmpeg(exe: &Path, path: &Path, (w, h): (u32, u32), fps: f64) -> Result<Mp4, OutputError> {
    let temp = TempFile::reserve(path);
    let mut held = pending();
    let child = Command::new(exe)
        .args([
            "-hide_banner",
            "-loglevel",
            "error",
            "-y",
            "-f",
            "rawvideo",
            "-pix_fmt",
            "rgba",
        ])
        .args([
            "-s",
            &format!("{w}x{h}"),
            "-framerate",
            &format!("{fps}"),
            "-i",
            "-",
        ])
        .args([
            "-vf",
            "pad=ceil(iw/2)*2:ceil(ih/2)*2",
            "-c:v",
            "libx264",
            "-pix_fmt",
            "yuv420p",
        ])
        .args(["-crf", "18", "-movflags", "+faststart", "-f", "mp4"])
        .arg(&temp.tmp)
        .stdin(Stdio::piped())
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .map_err(|e| OutputError::Ffmpeg(format!("could not start {}: {e}", exe.display())))?;
    held.children.push(child.id());
    drop(held);
    Ok(Mp4 { child, temp })
}

/// Forgets a reaped encoder, so an interrupt does not signal its (reusable) id.
fn forget_child(id: u32) {
    pending().children.retain(|&c| c != id);
}

impl Mp4 {
    fn write(&mut self, img: &RgbaImage) -> Result<(), OutputError> {
        let stdin = self
            .child
            .stdin
            .as_mut()
            .ok_or_else(|| OutputError::Ffmpeg("stdin closed".into()))?;
        stdin
            .write_all(img.as_raw())
            .map_err(|e| OutputError::Ffmpeg(format!("writing frames: {e}")))
    }

    /// Waits for ffmpeg and renames its file; the temporary is removed on any failure.
    fn finish(mut self) -> Result<PathBuf, OutputError> {
        drop(self.child.stdin.take());
        let id = self.child.id();
        let Mp4 { child, temp } = self;
        let out = child.wait_with_output();
        forget_child(id);
        let out = out.map_err(|e| OutputError::Ffmpeg(e.to_string()))?;
        if !out.status.success() {
            return Err(OutputError::Ffmpeg(format!(
                "{}: {}",
                out.status,
                String::from_utf8_lossy(&out.stderr).trim()
            )));
        }
        let path = temp.path.clone();
        temp.commit().map_err(|e| io_err(&path, e))?;
        Ok(path)
    }

    /// Stops ffmpeg; dropping the temporary removes its file.
    fn abort(mut self) {
        drop(self.child.stdin.take());
        let _ = self.child.kill();
        let _ = self.child.wait();
        forget_child(self.child.id());
    }
}

/// An animated GIF being written (every `stride`-th frame, downscaled to `width`).
struct Gif {
    enc: image::codecs::gif::GifEncoder<BufWriter<Latch<File>>>,
    /// The first write error, kept by the writer (the encoder's drop writes the trailer and
    /// drops any error).
    error: Arc<Mutex<Option<std::io::Error>>>,
    temp: TempFile,
    width: u32,
    stride: usize,
    delay_ms: u32,
}

impl Gif {
    fn start(path: &Path, width: u32, fps: f64, gif_fps: f64) -> Result<Gif, OutputError> {
        let (temp, f) = TempFile::create(path).map_err(|e| io_err(path, e))?;
        let error = Arc::new(Mutex::new(None));
        let latch = Latch {
            inner: f,
            error: Arc::clone(&error),
        };
        let mut enc = image::codecs::gif::GifEncoder::new_with_speed(BufWriter::new(latch), 20);
        enc.set_repeat(image::codecs::gif::Repeat::Infinite)
            .map_err(|e| encode_err(path, e))?;
        let gif_fps = if gif_fps.is_finite() && gif_fps > 0.0 {
            gif_fps.min(50.0)
        } else {
            15.0
        };
        let stride = ((fps / gif_fps).round() as usize).max(1);
        let delay_ms = ((1000.0 * stride as f64 / fps.max(1e-3)).round() as u32).clamp(20, 10_000);
        Ok(Gif {
            enc,
            error,
            temp,
            width: width.max(16),
            stride,
            delay_ms,
        })
    }

    fn add(&mut self, i: usize, img: &RgbaImage) -> Result<(), OutputError> {
        if !i.is_multiple_of(self.stride) {
            return Ok(());
        }
        let small = if img.width() > self.width {
            let h = ((img.height() as u64 * self.width as u64) / img.width() as u64).max(1) as u32;
            image::imageops::resize(img, self.width, h, image::imageops::FilterType::Triangle)
        } else {
            img.clone()
        };
        let frame = image::Frame::from_parts(
            small,
            0,
            0,
            image::Delay::from_numer_denom_ms(self.delay_ms, 1),
        );
        self.enc
            .encode_frame(frame)
            .map_err(|e| encode_err(&self.temp.path, e))
    }

    /// Writes the trailer and renames the file, unless a write failed.
    fn finish(self) -> Result<PathBuf, OutputError> {
        let Gif {
            enc, error, temp, ..
        } = self;
        drop(enc);
        let path = temp.path.clone();
        let failed = error.lock().unwrap_or_else(PoisonError::into_inner).take();
        if let Some(e) = failed {
            return Err(io_err(&path, e));
        }
        temp.commit().map_err(|e| io_err(&path, e))?;
        Ok(path)
    }
}

/// Where the frames of a sequence go: PNG files, a GIF, an MP4 (each optional).
pub(crate) struct Sinks {
    out_dir: Option<PathBuf>,
    fast_png: bool,
    gif: Option<Gif>,
    mp4: Option<Mp4>,
}

impl Sinks {
    /// Writes frame `i` to every sink.
    pub(crate) fn frame(&mut self, i: usize, img: &RgbaImage) -> Result<(), OutputError> {
        if let Some(dir) = &self.out_dir {
            write_png_atomic(img, &dir.join(format!("frame_{i:04}.png")), self.fast_png)?;
        }
        if let Some(g) = &mut self.gif {
            g.add(i, img)?;
        }
        if let Some(m) = &mut self.mp4 {
            m.write(img)?;
        }
        Ok(())
    }

    /// Closes the GIF and the MP4: (GIF, MP4) paths.
    pub(crate) fn finish(self) -> Result<(Option<PathBuf>, Option<PathBuf>), OutputError> {
        let gif = self.gif.map(Gif::finish).transpose()?;
        let mp4 = self.mp4.map(Mp4::finish).transpose()?;
        Ok((gif, mp4))
    }

    /// Removes the unfinished GIF and MP4.
    pub(crate) fn abort(self) {
        drop(self.gif);
        if let Some(m) = self.mp4 {
            m.abort();
        }
    }
}

impl Sinks {
    /// Opens the sinks `opts` asks for, for `w` x `h` frames. Fails before anything is rendered
    /// where an output is not writable or `ffmpeg` is missing.
    pub(crate) fn open(opts: &SinkSpec<'_>, w: u32, h: u32) -> Result<Sinks, OutputError> {
        if let Some(dir) = opts.out_dir {
            check_dir_writable(dir)?;
        }
        for p in opts.gif.iter().chain(opts.mp4.iter()) {
            let dir = match p.parent() {
                Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
                _ => PathBuf::from("."),
            };
            check_dir_writable(&dir)?;
        }
        let ffmpeg = match opts.mp4 {
            Some(_) => Some(find_ffmpeg().ok_or(OutputError::FfmpegMissing)?),
            None => None,
        };
        let gif = match opts.gif {
            Some(p) => Some(Gif::start(p, opts.gif_width, opts.fps, opts.gif_fps)?),
            None => None,
        };
        let mp4 = match (opts.mp4, &ffmpeg) {
            (Some(p), Some(exe)) => Some(start_ffmpeg(exe, p, (w, h), opts.fps)?),
            _ => None,
        };
        Ok(Sinks {
            out_dir: opts.out_dir.map(Path::to_path_buf),
            fast_png: opts.fast_png,
            gif,
            mp4,
        })
    }
}

use std::sync::atomic::{AtomicBool, AtomicI32, AtomicUsize, Ordering};

/// Jobs that hold a [`CooperativeStop`], the stop they were asked for and the signal that asked.
static COOPERATIVE: AtomicUsize = AtomicUsize::new(0);
static STOP: AtomicBool = AtomicBool::new(false);
static STOP_SIGNAL: AtomicI32 = AtomicI32::new(0);

/// While alive, SIGINT and SIGTERM ask the job to stop (its workers poll [`Self::flag`] between
/// units of work) instead of ending the process: the job then writes what it finished. A second
/// signal ends the process at once, as without the guard.
pub struct CooperativeStop(());

pub fn cooperative_stop() -> CooperativeStop {
    COOPERATIVE.fetch_add(1, Ordering::SeqCst);
    CooperativeStop(())
}

impl CooperativeStop {
    /// Set once a signal asked the job to stop.
    pub fn flag(&self) -> &'static AtomicBool {
        &STOP
    }

    /// The signal that asked, if one did.
    pub fn signal(&self) -> Option<i32> {
        let s = STOP_SIGNAL.load(Ordering::SeqCst);
        (s != 0).then_some(s)
    }
}

impl Drop for CooperativeStop {
    fn drop(&mut self) {
        COOPERATIVE.fetch_sub(1, Ordering::SeqCst);
    }
}

/// For the signal handler: true if a job holding a [`CooperativeStop`] will stop by itself (the
/// first signal only); false if the process should end now ([`abandon_and_exit`]).
pub fn request_stop(signal: i32) -> bool {
    if COOPERATIVE.load(Ordering::SeqCst) == 0 {
        return false;
    }
    if STOP_SIGNAL
        .compare_exchange(0, signal, Ordering::SeqCst, Ordering::SeqCst)
        .is_err()
    {
        return false;
    }
    STOP.store(true, Ordering::SeqCst);
    true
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
