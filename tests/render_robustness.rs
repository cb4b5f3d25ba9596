//! No input makes the renderer panic; errors are clear; sequences are written atomically.

use std::sync::{Mutex, OnceLock};

use nalgebra::Vector3;
mod common;

use common::scene_timeline;
use pivot::output::OutputError;
use pivot::render::{
    Backend, CameraOptions, RenderError, RenderOptions, Renderer, SequenceOptions, render_sequence,
};
use pivot::sim::snapshot::{Phase, Snapshot, SpacecraftState, Timeline, TimelineInfo};

fn renderer() -> &'static Mutex<Renderer> {
    static R: OnceLock<Mutex<Renderer>> = OnceLock::new();
    R.get_or_init(|| {
        let opts = RenderOptions {
            width: 320,
            height: 180,
            backend: Backend::Gl,
            ..Default::default()
        };
        Mutex::new(Renderer::new(&opts).expect("GL adapter"))
    })
}

/// A timeline that returns whatever it was given, however broken.
struct Weird {
    info: TimelineInfo,
    snap: Snapshot,
}

impl Timeline for Weird {
    fn info(&self) -> &TimelineInfo {
        &self.info
    }
    fn snapshot(&self, _t: f64) -> Snapshot {
        self.snap.clone()
    }
    fn phase_spans(&self) -> Vec<(f64, f64, Phase)> {
        vec![(f64::NAN, 5.0, Phase::Coast), (3.0, 1.0, Phase::SpinUp)]
    }
}

fn sc(p: Vector3<f64>, fuel: f64) -> SpacecraftState {
    SpacecraftState {
        position: p,
        velocity: Vector3::zeros(),
        thrust: Vector3::new(f64::NAN, 1.0, f64::INFINITY),
        fuel,
        dry: false,
    }
}

fn weird(spacecraft: Vec<SpacecraftState>, duration: f64, axis: Vector3<f64>) -> Weird {
    Weird {
        info: TimelineInfo {
            scene_name: String::new(),
            spacecraft_names: vec!["only one name".into()],
            initial_fuel: vec![0.0, f64::NAN],
            max_thrust: vec![],
            mu: f64::NAN,
            model: pivot::sim::model::Model::Jgcd,
            rotation_boundaries: vec![0.0, duration],
            thrusters: Vec::new(),
            attitudes: Vec::new(),
            environment: pivot::sim::orbit::Environment::FREE,
        },
        snap: Snapshot {
            t: 0.0,
            rotation_index: 7,
            spacecraft,
            rotation_point: Vector3::new(f64::NAN, 0.0, 0.0),
            rotation_point_velocity: Vector3::zeros(),
            axis,
            angle_turned: f64::NAN,
            angle_total: f64::INFINITY,
            phase: Phase::Done,
            limiting_spacecraft: 99,
            campaign: None,
        },
    }
}

#[test]
fn broken_inputs_render_without_panic() {
    let nan = Vector3::new(f64::NAN, 1.0, 2.0);
    let cases = [
        weird(vec![], 0.0, Vector3::z()),
        weird(vec![sc(nan, f64::NAN)], f64::NAN, Vector3::zeros()),
        weird(
            vec![sc(Vector3::zeros(), -1.0), sc(Vector3::zeros(), 1e300)],
            -5.0,
            Vector3::new(f64::NAN, 0.0, 0.0),
        ),
        weird(
            vec![
                sc(Vector3::new(1e12, 0.0, 0.0), 1.0),
                sc(Vector3::new(-1e12, 3.0, 0.0), 1.0),
            ],
            1e9,
            Vector3::new(0.0, 1.0, 0.0),
        ),
        weird(
            vec![sc(Vector3::new(5.0, 5.0, 5.0), 1.0)],
            10.0,
            Vector3::x(),
        ),
    ];
    let mut r = renderer().lock().unwrap_or_else(|p| p.into_inner());
    for top in [false, true] {
        r.set_camera(CameraOptions {
            top_view: top,
            ..Default::default()
        })
        .unwrap();
        for (i, tl) in cases.iter().enumerate() {
            for t in [0.0, f64::NAN, -1.0, f64::INFINITY, 1e20] {
                let img = r
                    .render(tl, t)
                    .unwrap_or_else(|e| panic!("case {i} t {t}: {e}"));
                assert_eq!(img.dimensions(), (320, 180));
            }
        }
    }
}

/// A point cloud's worth of spacecraft (past `limits::SWARM_POINT_CLOUD`), a third of them
/// nowhere, with broken tanks: drawn through the whole snapshot (no rigid motion), no panic.
#[test]
fn a_broken_swarm_renders_without_panic() {
    let n = pivot::limits::SWARM_POINT_CLOUD + 10;
    let spacecraft = (0..n)
        .map(|i| {
            let x = i as f64;
            let p = if i % 3 == 0 {
                Vector3::new(f64::NAN, x, 0.0)
            } else {
                Vector3::new(x.sin() * 500.0, x.cos() * 500.0, (i % 7) as f64)
            };
            let mut s = sc(p, [1.0, -1.0, f64::NAN, 0.0][i % 4]);
            s.dry = i % 5 == 0;
            s
        })
        .collect();
    let tl = weird(spacecraft, 100.0, Vector3::z());
    let mut r = renderer().lock().unwrap_or_else(|p| p.into_inner());
    r.set_camera(CameraOptions::default()).unwrap();
    for t in [0.0, 50.0, f64::NAN] {
        let img = r.render(&tl, t).unwrap_or_else(|e| panic!("t {t}: {e}"));
        assert_eq!(img.dimensions(), (320, 180));
    }
    let f = r.frame(&tl, 50.0);
    let cloud = f.cloud.expect("a point cloud");
    assert_eq!(cloud.positions.map(|p| p.len()), Some(n));
    let fuel = f.fuel.expect("a fuel summary");
    // Every tank that is empty, below empty or flagged dry counts as dry.
    let dry = (0..n)
        .filter(|i| i % 5 == 0 || i % 4 == 1 || i % 4 == 3)
        .count();
    assert_eq!(fuel.dry, dry);
}

#[test]
fn invalid_options_are_errors() {
    for (w, h) in [(0, 10), (10, 0), (100_000, 100), (15, 15)] {
        let o = RenderOptions {
            width: w,
            height: h,
            ..Default::default()
        };
        assert!(matches!(
            Renderer::new(&o),
            Err(RenderError::InvalidOptions(_))
        ));
    }
    let mut o = RenderOptions::default();
    o.camera.fov_deg = f64::NAN;
    assert!(matches!(o.validate(), Err(RenderError::InvalidOptions(_))));
    o.camera.fov_deg = 30.0;
    o.camera.distance = Some(-1.0);
    assert!(matches!(o.validate(), Err(RenderError::InvalidOptions(_))));
}

#[test]
fn no_adapter_message_says_what_to_install() {
    let e = RenderError::NoAdapter {
        tried: "vulkan, gl".into(),
        details: String::new(),
    };
    let s = e.to_string();
    assert!(s.contains("vulkan, gl"), "{s}");
    assert!(s.contains("mesa-vulkan-drivers libvulkan1"), "{s}");
    assert!(s.contains("EGL"), "{s}");
    // The library names no flag and says it in one line; the command line adds the flag.
    assert!(!s.contains('\n') && !s.contains("--"), "{s}");
    let cli = pivot::cli::CliError::from(e).to_string();
    assert!(cli.starts_with(&s) && cli.contains("--backend gl"), "{cli}");
}

fn ffmpeg_on_path() -> bool {
    std::env::var_os("PATH")
        .map(|p| std::env::split_paths(&p).any(|d| d.join("ffmpeg").is_file()))
        .unwrap_or(false)
}

#[test]
fn the_field_of_view_range_is_the_scene_validators() {
    use pivot::limits::FOV_DEG;
    let mut o = RenderOptions::default();
    for (fov, ok) in [
        (FOV_DEG.min, true),
        (FOV_DEG.max, true),
        (160.0, false),
        (0.5, false),
    ] {
        o.camera.fov_deg = fov;
        assert_eq!(o.validate().is_ok(), ok, "{fov}");
    }
    o.camera.fov_deg = 160.0;
    let e = o.validate().unwrap_err().to_string();
    assert!(e.contains("1 to 150 degrees"), "{e}");
    o.camera.fov_deg = 35.0;
    o.width = pivot::limits::MAX_SIDE + 1;
    let e = o.validate().unwrap_err().to_string();
    assert!(e.contains("16x16 to 8192x8192"), "{e}");
}

#[test]
fn unwritable_out_dir_fails_before_rendering() {
    let tmp = common::temp_dir("file").join("not-a-dir");
    std::fs::write(&tmp, b"not a dir").unwrap();
    let opts = SequenceOptions {
        out_dir: Some(tmp.join("frames")),
        frames: 3,
        ..Default::default()
    };
    let tl = scene_timeline("default.toml", false);
    let mut r = renderer().lock().unwrap_or_else(|p| p.into_inner());
    let mut calls = 0;
    let res = render_sequence(&mut r, &tl, &opts, &mut |_| calls += 1);
    assert!(
        matches!(
            res,
            Err(RenderError::Output(OutputError::OutDirNotWritable { .. }))
        ),
        "{res:?}"
    );
    assert_eq!(calls, 0, "no frame may be rendered");
    std::fs::remove_file(&tmp).unwrap();
}

#[test]
fn mp4_without_ffmpeg_is_a_clear_error() {
    if ffmpeg_on_path() {
        eprintln!("ffmpeg is installed: skipping the missing-ffmpeg check");
        return;
    }
    let dir = common::temp_dir("mp4");
    let opts = SequenceOptions {
        out_dir: None,
        frames: 2,
        mp4: Some(dir.join("x.mp4")),
        ..Default::default()
    };
    let tl = scene_timeline("default.toml", false);
    let mut r = renderer().lock().unwrap_or_else(|p| p.into_inner());
    let res = render_sequence(&mut r, &tl, &opts, &mut |_| {});
    let e = res.unwrap_err();
    assert!(matches!(e, RenderError::Output(OutputError::FfmpegMissing)));
    assert!(e.to_string().contains("ffmpeg"));
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn sequence_writes_all_frames_atomically_with_gif() {
    let dir = common::temp_dir("seq");
    let opts = SequenceOptions {
        out_dir: Some(dir.clone()),
        frames: 6,
        fps: 6.0,
        gif: Some(dir.join("anim.gif")),
        gif_width: 160,
        gif_fps: 3.0,
        ..Default::default()
    };
    let tl = scene_timeline("acc-dynamic-c.toml", false);
    let mut r = renderer().lock().unwrap_or_else(|p| p.into_inner());
    let mut seen = Vec::new();
    let rep = render_sequence(&mut r, &tl, &opts, &mut |p| seen.push(p.done)).unwrap();
    assert_eq!(rep.frames, 6);
    assert_eq!(seen, vec![1, 2, 3, 4, 5, 6]);
    let mut names: Vec<String> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    assert_eq!(
        names,
        vec![
            "anim.gif",
            "frame_0000.png",
            "frame_0001.png",
            "frame_0002.png",
            "frame_0003.png",
            "frame_0004.png",
            "frame_0005.png"
        ],
        "no temporary file may remain"
    );
    let first = image::open(dir.join("frame_0000.png")).unwrap();
    assert_eq!((first.width(), first.height()), (320, 180));
    // Every other frame goes into the GIF (6 fps -> 3 fps).
    let f = std::fs::File::open(dir.join("anim.gif")).unwrap();
    let dec = image::codecs::gif::GifDecoder::new(std::io::BufReader::new(f)).unwrap();
    use image::AnimationDecoder;
    let frames = dec.into_frames().collect_frames().unwrap();
    assert_eq!(frames.len(), 3);
    assert_eq!(frames[0].buffer().width(), 160);
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn mp4_is_written_when_ffmpeg_is_there() {
    if !ffmpeg_on_path() {
        eprintln!("no ffmpeg: skipping the MP4 check");
        return;
    }
    let dir = common::temp_dir("mp4ok");
    let opts = SequenceOptions {
        out_dir: None,
        frames: 5,
        fps: 10.0,
        mp4: Some(dir.join("x.mp4")),
        ..Default::default()
    };
    let tl = scene_timeline("default.toml", false);
    let mut r = renderer().lock().unwrap_or_else(|p| p.into_inner());
    let rep = render_sequence(&mut r, &tl, &opts, &mut |_| {}).unwrap();
    let mp4 = rep.mp4.unwrap();
    assert!(std::fs::metadata(&mp4).unwrap().len() > 1000);
    let names: Vec<_> = std::fs::read_dir(&dir).unwrap().collect();
    assert_eq!(names.len(), 1, "no temporary file may remain");
    std::fs::remove_dir_all(&dir).unwrap();
}
