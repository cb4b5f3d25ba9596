//! Image snapshot tests. The GL backend (llvmpipe here, no install needed) is the default, with
//! goldens in tests/snapshots/gl/; `PIVOT_TEST_BACKEND=vulkan` runs the lavapipe set in
//! tests/snapshots/vulkan/ (backends differ slightly, so each has its own goldens).
//! Regenerate with `UPDATE_SNAPSHOTS=1 cargo test --test render_snapshots`. The snapshot helper
//! itself (tests/common/snapshot.rs) is tested here too.

use std::path::PathBuf;
use std::sync::{Mutex, OnceLock};

mod common;

use common::frames::expected_bodies;
use common::scene_timeline;
use common::snapshot::{
    ExpectedBody, Tolerance, check_not_blank, check_snapshot, test_backend as backend,
};
use pivot::render::{CameraOptions, RenderOptions, Renderer};
use pivot::sim::snapshot::Timeline;

const W: u32 = 480;
const H: u32 = 270;

fn renderer() -> &'static Mutex<Renderer> {
    static R: OnceLock<Mutex<Renderer>> = OnceLock::new();
    R.get_or_init(|| {
        let opts = RenderOptions {
            width: W,
            height: H,
            backend: backend().1,
            ..Default::default()
        };
        Mutex::new(
            Renderer::new(&opts)
                .unwrap_or_else(|e| panic!("snapshot tests need the {} backend: {e}", backend().0)),
        )
    })
}

fn dir() -> PathBuf {
    common::root().join("tests/snapshots").join(backend().0)
}

fn snapshot(name: &str, tl: &dyn Timeline, t: f64, camera: CameraOptions) {
    snapshot_of(name, tl, t, camera, |b| b);
}

/// The bodies of `all` that no other body overlaps on screen: a swarm's detailed bodies crowd
/// a small image, where a nearer one may hide another.
fn apart(all: Vec<ExpectedBody>) -> Vec<ExpectedBody> {
    let far =
        |a: &ExpectedBody, b: &ExpectedBody| (a.x - b.x).hypot(a.y - b.y) > a.r_px + b.r_px + 1.0;
    all.iter()
        .enumerate()
        .filter(|(i, a)| all.iter().enumerate().all(|(j, b)| j == *i || far(a, b)))
        .map(|(_, a)| *a)
        .collect()
}

/// [`snapshot`], with the bodies the not-blank check looks for picked by `pick`.
fn snapshot_of(
    name: &str,
    tl: &dyn Timeline,
    t: f64,
    camera: CameraOptions,
    pick: impl FnOnce(Vec<ExpectedBody>) -> Vec<ExpectedBody>,
) {
    let mut r = renderer().lock().unwrap_or_else(|p| p.into_inner());
    r.set_camera(camera).unwrap();
    let img = r.render(tl, t).unwrap();
    let bodies = pick(expected_bodies(&mut r, tl, t));
    assert!(!bodies.is_empty() || tl.info().spacecraft_names.is_empty());
    // Never accept a blank or broken image as a golden.
    check_not_blank(&img, 300, &bodies).unwrap_or_else(|e| panic!("{name}: {e}"));
    let tol = Tolerance {
        channel_threshold: 3,
        max_differing_pixels: (W * H / 1000) as usize,
    };
    check_snapshot(&dir(), name, &img, tol).unwrap_or_else(|e| panic!("{e}"));
}

fn persp() -> CameraOptions {
    CameraOptions::default()
}

#[test]
fn table1_start() {
    snapshot(
        "table1_start",
        &scene_timeline("default.toml", false),
        0.0,
        persp(),
    );
}

/// The sunshield's thrusters fire in spin-up: a plume at each firing nozzle.
#[test]
fn sunshield_plumes_spin_up() {
    snapshot(
        "sunshield_plumes_spin_up",
        &scene_timeline("hardware-sunshield.toml", false),
        3000.0,
        persp(),
    );
}

#[test]
fn table1_mid_spin_up() {
    snapshot(
        "table1_mid_spin_up",
        &scene_timeline("default.toml", false),
        900.0,
        persp(),
    );
}

#[test]
fn table1_end() {
    snapshot(
        "table1_end",
        &scene_timeline("default.toml", false),
        40_000.0,
        persp(),
    );
}

#[test]
fn dynamic_point_mid() {
    snapshot(
        "dynamic_point_mid",
        &scene_timeline("acc-dynamic-c.toml", false),
        500.0,
        persp(),
    );
}

#[test]
fn near_empty_late() {
    snapshot(
        "near_empty_late",
        &scene_timeline("fault-sc3-runs-dry.toml", true),
        18_500.0,
        persp(),
    );
}

#[test]
fn runs_dry_late() {
    snapshot(
        "runs_dry_late",
        &scene_timeline("fault-sc3-runs-dry.toml", true),
        38_000.0,
        persp(),
    );
}

#[test]
fn top_view_mid() {
    let cam = CameraOptions {
        top_view: true,
        ..Default::default()
    };
    snapshot(
        "top_view_mid",
        &scene_timeline("default.toml", false),
        20_000.0,
        cam,
    );
}

/// A swarm of 10^5 as a point cloud: every k-th spacecraft in detail, the limiting one labelled,
/// the fuel panel a summary.
#[test]
fn swarm_100000_mid() {
    let tl = scene_timeline("swarm-100000.toml", false);
    let t = 0.5 * tl.info().duration();
    snapshot_of("swarm_100000_mid", &tl, t, persp(), |all| {
        let n = all.len();
        let kept = apart(all);
        // At 480x270 about one detailed body in four stands apart from the others.
        assert!(kept.len() * 5 > n, "{} of {n} apart", kept.len());
        kept
    });
}

/// A campaign scene's time line as `pivot render` flies it (the scene's default strategy).
fn campaign_timeline(file: &str) -> pivot::sim::timeline::CampaignTimeline {
    let scene = pivot::scene::Scene::load(&common::scene_path(file)).unwrap();
    let spec = scene.campaign.as_ref().unwrap();
    let strategy = pivot::sim::timeline::campaign_strategy(spec, None).unwrap();
    scene.campaign_timeline(strategy, &|| {}).unwrap()
}

/// Mid-slew of the fifth retarget (6000 s each): the target's ring, the boresight, and the caption
/// "retarget 5/36 · equalised".
#[test]
fn campaign_mid_retarget() {
    let tl = campaign_timeline("campaign-acc-planar.toml");
    let cs = tl.snapshot(27_000.0).campaign.unwrap();
    assert_eq!((cs.retarget, cs.retargets), (5, 36));
    snapshot("campaign_mid_retarget", &tl, 27_000.0, persp());
}

/// `pivot render` of a campaign: the strategy is one the scene lists, a campaign is not flown in
/// closed loop, and `--strategy` needs a campaign; each a one-line error with status 2 before any
/// rendering.
#[test]
fn campaign_render_flags_are_checked_first() {
    let out = common::temp_dir("campaign-flags");
    let out_s = out.to_str().unwrap();
    let cases: [(&str, &[&str], &str); 3] = [
        (
            "campaign-acc-planar.toml",
            &["--strategy", "dynamic"],
            "error: --strategy dynamic: allowed: a strategy the scene's [campaign] lists (centroid, min-fuel, equalised)",
        ),
        (
            "default.toml",
            &["--strategy", "centroid"],
            "error: --strategy centroid: allowed: only with a scene that has a [campaign] table",
        ),
        (
            "campaign-acc-planar.toml",
            &["--closed-loop"],
            "error: --closed-loop: allowed: only for a scene without a [campaign] table (",
        ),
    ];
    for (file, flags, want) in cases {
        let scene = common::scene_path(file);
        let mut args = vec!["render", scene.to_str().unwrap(), "--out", out_s];
        args.extend_from_slice(flags);
        let o = common::pivot(&args);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{err}");
        assert_eq!(err.lines().count(), 1, "{err}");
        assert!(err.contains(want), "{err}");
    }
    assert!(std::fs::read_dir(&out).unwrap().next().is_none());
    std::fs::remove_dir_all(&out).unwrap();
}

mod snapshot_helper {
    use super::common::snapshot::*;
    use image::{Rgba, RgbaImage};

    fn img(w: u32, h: u32, c: [u8; 4]) -> RgbaImage {
        RgbaImage::from_pixel(w, h, Rgba(c))
    }

    #[test]
    fn compare_counts_pixels_over_the_threshold() {
        let a = img(4, 4, [10, 10, 10, 255]);
        let mut b = a.clone();
        b.put_pixel(0, 0, [13, 10, 10, 255].into());
        b.put_pixel(1, 0, [20, 10, 10, 255].into());
        let c = compare(&a, &b, 3).unwrap();
        assert_eq!(c.differing_pixels, 1);
        assert_eq!(c.max_channel_delta, 10);
        assert_eq!(c.diff.get_pixel(1, 0), &Rgba([255, 0, 255, 255]));
        assert!(compare(&a, &img(4, 5, [0; 4]), 3).is_none());
    }

    #[test]
    fn failing_snapshot_writes_new_and_diff() {
        if update_requested() {
            return;
        }
        let dir = super::common::temp_dir("snap");
        let golden = img(8, 8, [0, 0, 0, 255]);
        golden.save(golden_path(&dir, "x")).unwrap();
        let tol = Tolerance {
            channel_threshold: 2,
            max_differing_pixels: 3,
        };
        assert!(check_snapshot(&dir, "x", &golden, tol).is_ok());
        let mut other = golden.clone();
        for x in 0..4 {
            other.put_pixel(x, 0, [50, 0, 0, 255].into());
        }
        let e = check_snapshot(&dir, "x", &other, tol).unwrap_err();
        assert!(e.contains("4 pixels differ"), "{e}");
        assert!(dir.join("x.new.png").is_file());
        assert!(dir.join("x.diff.png").is_file());
        // Passing again removes the artefacts.
        assert!(check_snapshot(&dir, "x", &golden, tol).is_ok());
        assert!(!dir.join("x.new.png").exists());
        // A missing golden is an error that leaves the render to look at.
        assert!(check_snapshot(&dir, "missing", &golden, tol).is_err());
        assert!(dir.join("missing.new.png").is_file());
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn blank_images_are_rejected() {
        let black = img(64, 64, [0, 0, 0, 255]);
        assert!(check_not_blank(&black, 10, &[]).is_err());
        let mut noisy = black.clone();
        for (i, p) in noisy.pixels_mut().enumerate() {
            *p = Rgba([(i % 256) as u8, (i / 256) as u8, 0, 255]);
        }
        assert!(check_not_blank(&noisy, 10, &[]).is_ok());
        let body = ExpectedBody {
            x: 10.0,
            y: 10.0,
            r_px: 5.0,
            rgb: [0.3, 0.64, 1.0],
        };
        assert!(check_not_blank(&noisy, 10, &[body]).is_err());
        for y in 7..14 {
            for x in 7..14 {
                noisy.put_pixel(x, y, [77, 163, 255, 255].into());
            }
        }
        assert!(check_not_blank(&noisy, 10, &[body]).is_ok());
    }
}
