//! SIGINT and SIGTERM sent to real `pivot` processes in the middle of their work: the exit status
//! is 130 or 143, no temporary or truncated file is left, finished outputs are complete and files
//! that were in the folder before stay as they were.

mod common;

use std::os::unix::process::ExitStatusExt;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, ExitStatus, Stdio};
use std::time::{Duration, Instant};

use common::{PIVOT, root, temp_dir};

fn start(args: &[&str], stdout: Stdio) -> Child {
    Command::new(PIVOT)
        .args(args)
        .current_dir(root())
        .stdout(stdout)
        .stderr(Stdio::piped())
        .spawn()
        .expect("start pivot")
}

/// Waits (at most a minute) until `ready` holds, while the child still runs.
fn wait_until(child: &mut Child, what: &str, ready: impl Fn() -> bool) {
    let start = Instant::now();
    while !ready() {
        if let Some(status) = child.try_wait().unwrap() {
            panic!("pivot ended ({status}) before {what}");
        }
        assert!(start.elapsed() < Duration::from_secs(60), "no {what}");
        std::thread::sleep(Duration::from_millis(2));
    }
}

fn signal(child: &Child, sig: libc::c_int) {
    // Sound: a plain system call on our own child, not yet reaped.
    let r = unsafe { libc::kill(child.id() as libc::pid_t, sig) };
    assert_eq!(r, 0, "kill");
}

fn finish(child: Child) -> (ExitStatus, String) {
    let out = child.wait_with_output().unwrap();
    (
        out.status,
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

fn names(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    v.sort();
    v
}

fn temporaries(dir: &Path) -> Vec<String> {
    names(dir)
        .into_iter()
        .filter(|n| n.contains(".tmp") || n.starts_with(".pivot"))
        .collect()
}

/// Files that were in the output folder before the run, with their contents.
fn plant(dir: &Path, files: &[(&str, &str)]) {
    for (name, text) in files {
        std::fs::write(dir.join(name), text).unwrap();
    }
}

fn assert_kept(dir: &Path, files: &[(&str, &str)]) {
    for (name, text) in files {
        let now = std::fs::read_to_string(dir.join(name))
            .unwrap_or_else(|e| panic!("{name} was there before the run: {e}"));
        assert_eq!(&now, text, "{name} changed");
    }
}

fn expected_status(sig: libc::c_int) -> i32 {
    128 + sig
}

/// A long sequence (100 000 small frames and a GIF) interrupted once a few frames are on disk.
fn interrupt_render(sig: libc::c_int) {
    let dir = temp_dir("interrupt-render");
    let before = [("notes.txt", "mine"), ("anim.gif", "an older GIF")];
    plant(&dir, &before);
    let gif = dir.join("anim.gif");
    let args = [
        "render",
        "scenes/default.toml",
        "--frames",
        "100000",
        "--size",
        "64x64",
        "--out",
        dir.to_str().unwrap(),
        "--gif",
        gif.to_str().unwrap(),
    ];
    let mut child = start(&args, Stdio::null());
    wait_until(&mut child, "frame_0003.png", || {
        dir.join("frame_0003.png").exists()
    });
    signal(&child, sig);
    let (status, err) = finish(child);
    assert_eq!(status.code(), Some(expected_status(sig)), "{status}: {err}");
    assert!(err.contains("interrupted by SIG"), "{err}");
    assert_eq!(temporaries(&dir), Vec::<String>::new());
    assert_kept(&dir, &before);
    let frames: Vec<PathBuf> = names(&dir)
        .into_iter()
        .filter(|n| n.starts_with("frame_"))
        .map(|n| dir.join(n))
        .collect();
    assert!(
        frames.len() >= 4 && frames.len() < 100_000,
        "{}",
        frames.len()
    );
    for f in &frames {
        let img = image::open(f).unwrap_or_else(|e| panic!("{}: {e}", f.display()));
        assert_eq!((img.width(), img.height()), (64, 64), "{}", f.display());
    }
}

#[test]
fn sigint_during_render_keeps_whole_frames_and_the_older_gif() {
    interrupt_render(libc::SIGINT);
}

#[test]
fn sigterm_during_render_keeps_whole_frames_and_the_older_gif() {
    interrupt_render(libc::SIGTERM);
}

/// The default scene flown with 600 000 RK4 steps, every one kept: a CSV of about 400 MB, so
/// the signal arrives while it is being written.
fn long_scene(dir: &Path) -> PathBuf {
    let text = std::fs::read_to_string(root().join("scenes/default.toml")).unwrap();
    let path = dir.join("long.toml");
    let extra = "\n[simulation]\nsteps = 600000\nsample_every = 1\n";
    std::fs::write(&path, text + extra).unwrap();
    path
}

fn interrupt_simulate(sig: libc::c_int) {
    let dir = temp_dir("interrupt-simulate");
    let scene = long_scene(&dir);
    let before = [("series.csv", "an older series"), ("notes.txt", "mine")];
    plant(&dir, &before);
    let csv = dir.join("series.csv");
    let args = [
        "simulate",
        scene.to_str().unwrap(),
        "--csv",
        csv.to_str().unwrap(),
    ];
    let mut child = start(&args, Stdio::null());
    // The series is written to a temporary next to series.csv once the flight is done.
    wait_until(&mut child, "the CSV's temporary", || {
        names(&dir).iter().any(|n| n.starts_with(".series.csv."))
    });
    signal(&child, sig);
    let (status, err) = finish(child);
    assert_eq!(status.code(), Some(expected_status(sig)), "{status}: {err}");
    assert_eq!(temporaries(&dir), Vec::<String>::new());
    assert_kept(&dir, &before);
    assert_eq!(names(&dir), ["long.toml", "notes.txt", "series.csv"]);
}

#[test]
fn sigint_while_simulate_writes_its_csv_leaves_the_older_csv() {
    interrupt_simulate(libc::SIGINT);
}

#[test]
fn sigterm_while_simulate_writes_its_csv_leaves_the_older_csv() {
    interrupt_simulate(libc::SIGTERM);
}

/// `pivot plan --json > file` of the 10 000-spacecraft swarm (4 MB), signalled at delays spread
/// over its run: the file holds the whole JSON or nothing, whatever the moment.
#[test]
fn plan_json_on_standard_output_is_whole_or_absent() {
    let dir = temp_dir("interrupt-plan");
    let (mut whole, mut none) = (0, 0);
    for i in 0..24u64 {
        let path = dir.join(format!("plan-{i}.json"));
        let file = std::fs::File::create(&path).unwrap();
        let child = start(&["plan", "scenes/swarm-10000.toml", "--json"], file.into());
        std::thread::sleep(Duration::from_millis(5 * i));
        signal(&child, libc::SIGTERM);
        let (status, err) = finish(child);
        // Before the handler is installed the signal's default action ends it.
        let by_signal = status.signal() == Some(libc::SIGTERM);
        assert!(
            status.success() || status.code() == Some(143) || by_signal,
            "{status}: {err}"
        );
        let text = std::fs::read_to_string(&path).unwrap();
        if text.is_empty() {
            assert!(!status.success(), "a finished plan printed nothing");
            none += 1;
        } else {
            let v: Result<serde_json::Value, _> = serde_json::from_str(&text);
            assert!(
                v.is_ok(),
                "run {i} ({status}) left {} bytes of partial JSON",
                text.len()
            );
            whole += 1;
        }
    }
    assert_eq!(whole + none, 24);
    assert!(none > 0, "no run was interrupted before it printed");
}

/// A folder holding an `ffmpeg` that stands in for the real one (not installed here): it copies
/// the raw frames from its stdin into the file named last on its command line, or fails.
fn fake_ffmpeg(label: &str, body: &str) -> PathBuf {
    use std::os::unix::fs::PermissionsExt;
    let bin = temp_dir(label);
    let exe = bin.join("ffmpeg");
    std::fs::write(
        &exe,
        format!("#!/bin/sh\nfor a; do out=\"$a\"; done\n{body}\n"),
    )
    .unwrap();
    std::fs::set_permissions(&exe, std::fs::Permissions::from_mode(0o755)).unwrap();
    bin
}

fn path_with(bin: &Path) -> String {
    format!(
        "{}:{}",
        bin.display(),
        std::env::var("PATH").unwrap_or_default()
    )
}

fn render_mp4(dir: &Path, bin: &Path, frames: &str) -> Child {
    let mp4 = dir.join("anim.mp4");
    Command::new(PIVOT)
        .args([
            "render",
            "scenes/default.toml",
            "--frames",
            frames,
            "--size",
            "64x64",
        ])
        .args([
            "--out",
            dir.to_str().unwrap(),
            "--mp4",
            mp4.to_str().unwrap(),
        ])
        .env("PATH", path_with(bin))
        .current_dir(root())
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .expect("start pivot")
}

#[test]
fn sigint_while_the_encoder_writes_an_mp4_leaves_the_older_mp4_and_no_temporary() {
    let bin = fake_ffmpeg("fake-ffmpeg-cat", "exec cat > \"$out\"");
    let dir = temp_dir("interrupt-mp4");
    let before = [("anim.mp4", "an older MP4")];
    plant(&dir, &before);
    let mut child = render_mp4(&dir, &bin, "100000");
    wait_until(&mut child, "frame_0003.png", || {
        dir.join("frame_0003.png").exists()
    });
    signal(&child, libc::SIGINT);
    let (status, err) = finish(child);
    assert_eq!(status.code(), Some(130), "{status}: {err}");
    assert_eq!(temporaries(&dir), Vec::<String>::new());
    assert_kept(&dir, &before);
}

#[test]
fn a_failing_encoder_is_one_clear_line_and_leaves_the_older_mp4() {
    let bin = fake_ffmpeg(
        "fake-ffmpeg-fails",
        "cat > /dev/null; echo 'no codec' >&2; exit 1",
    );
    let dir = temp_dir("failing-mp4");
    let before = [("anim.mp4", "an older MP4")];
    plant(&dir, &before);
    let (status, err) = finish(render_mp4(&dir, &bin, "3"));
    // An encoder's failure is a failed write, not bad input: status 1.
    assert_eq!(status.code(), Some(1), "{err}");
    let lines: Vec<&str> = err.lines().filter(|l| !l.trim().is_empty()).collect();
    assert_eq!(lines.len(), 1, "{err}");
    assert!(
        lines[0] == "error: ffmpeg failed: exit status: 1: no codec",
        "{err}"
    );
    assert_eq!(temporaries(&dir), Vec::<String>::new());
    assert_kept(&dir, &before);
}
