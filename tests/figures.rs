//! `pivot figure`: each command renders a non-blank PNG of the asked size, the cost map's least
//! pixel lies within a cell of the planner's optimum, the cost figure of JGCD Table 1 case (a) is a
//! snapshot, and bad input gives a clear error and a non-zero exit, never a panic.
//!
//! Snapshot: `tests/snapshots/figures/cost_figure4a.png`. A pixel differs when one of its channels
//! differs by more than `CHANNEL_TOLERANCE`; the test fails when more than `PIXEL_BUDGET` of the
//! pixels differ (a contour edge moving by one pixel on another machine stays within it). On
//! failure the shared snapshot helper (tests/common/snapshot.rs) writes `cost_figure4a.new.png`
//! (what was drawn) and `cost_figure4a.diff.png` (differing pixels in magenta) next to the
//! golden. Regenerate the golden with `UPDATE_SNAPSHOTS=1 cargo test --release --test figures`.

use std::collections::HashSet;
use std::path::{Path, PathBuf};

mod common;

use common::snapshot::{Tolerance, check_snapshot};
use common::{pivot, root};
use pivot::figure::{Image, cost};
use pivot::scene::Scene;

const CHANNEL_TOLERANCE: u8 = 48;
const PIXEL_BUDGET: f64 = 0.005;

/// A shipped scene by its stem (`"jgcd-figure4a"`).
fn scene(stem: &str) -> PathBuf {
    common::scene_path(&format!("{stem}.toml"))
}

/// A path in this process's own fresh temp folder.
fn tmp(name: &str) -> PathBuf {
    static DIR: std::sync::OnceLock<PathBuf> = std::sync::OnceLock::new();
    DIR.get_or_init(|| common::temp_dir("figures")).join(name)
}

fn distinct_colours(img: &Image) -> usize {
    img.rgb
        .chunks_exact(3)
        .map(|p| [p[0], p[1], p[2]])
        .collect::<HashSet<_>>()
        .len()
}

/// Runs a figure command writing `out` and checks the PNG: the asked size, many colours, and
/// not mostly one colour.
fn check_command(args: &[&str], out: &Path, size: (u32, u32), min_colours: usize) {
    let _ = std::fs::remove_file(out);
    let o = pivot(args);
    assert!(
        o.status.success(),
        "pivot {args:?} failed: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    let img = Image::read_png(out).unwrap();
    assert_eq!((img.width, img.height), size, "{args:?}");
    let colours = distinct_colours(&img);
    assert!(colours >= min_colours, "{args:?}: only {colours} colours");
    let white = img
        .rgb
        .chunks_exact(3)
        .filter(|p| p == &[255, 255, 255])
        .count();
    let total = (img.width * img.height) as usize;
    assert!(white < total * 97 / 100, "{args:?}: almost blank");
}

#[test]
fn cost_command_renders_the_asked_size() {
    let out = tmp("cost.png");
    let s = scene("jgcd-figure4c");
    check_command(
        &[
            "figure",
            "cost",
            s.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
            "--size",
            "520x470",
        ],
        &out,
        (520, 470),
        40,
    );
}

#[test]
fn cost_command_of_a_later_rotation() {
    let out = tmp("cost-k3.png");
    let s = scene("jgcd-random-15-mu100");
    check_command(
        &[
            "figure",
            "cost",
            s.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
            "--rotation",
            "3",
            "--size",
            "400x380",
        ],
        &out,
        (400, 380),
        40,
    );
}

#[test]
fn fuel_command_renders_the_asked_size() {
    let out = tmp("fuel.png");
    let a = scene("acc-fixed-mu0");
    check_command(
        &[
            "figure",
            "fuel",
            a.to_str().unwrap(),
            "--mu",
            "0,1000,1e5",
            "--out",
            out.to_str().unwrap(),
            "--size",
            "600x400",
        ],
        &out,
        (600, 400),
        20,
    );
    let out = tmp("fuel-used.png");
    let b: Vec<String> = ["mu0", "mu100", "mu1e5"]
        .iter()
        .map(|m| {
            scene(&format!("jgcd-simulation-90deg-{m}"))
                .to_string_lossy()
                .into_owned()
        })
        .collect();
    let mut args = vec!["figure", "fuel"];
    args.extend(b.iter().map(String::as_str));
    args.extend(["--show", "used", "--out", out.to_str().unwrap()]);
    check_command(&args, &out, (720, 500), 20);
}

#[test]
fn paths_command_renders_the_asked_size() {
    for stem in ["acc-dynamic-c", "acc-fixed-mu1e5"] {
        let out = tmp(&format!("paths-{stem}.png"));
        let s = scene(stem);
        check_command(
            &[
                "figure",
                "paths",
                s.to_str().unwrap(),
                "--out",
                out.to_str().unwrap(),
                "--size",
                "450x430",
            ],
            &out,
            (450, 430),
            20,
        );
    }
}

#[test]
fn all_writes_every_figure_small_enough() {
    let dir = tmp("all");
    let _ = std::fs::remove_dir_all(&dir);
    let o = pivot(&["figure", "all", "--out", dir.to_str().unwrap()]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert_eq!(
        stdout.lines().count(),
        pivot::figure::all::JOBS.len(),
        "{stdout}"
    );
    for job in pivot::figure::all::JOBS {
        let p = dir.join(job.file_name());
        let len = std::fs::metadata(&p).unwrap().len();
        assert!(len < 200_000, "{}: {len} bytes", p.display());
        let img = Image::read_png(&p).unwrap();
        assert!((300..=900).contains(&img.width), "{}", p.display());
        assert!(distinct_colours(&img) >= 20, "{}", p.display());
    }
}

/// The least pixel of the map lies within one cell (in each direction) of the planner's optimum.
#[test]
fn cost_minimum_pixel_is_at_the_optimum() {
    // acc-fixed-mu1e5 is left out: it has two mirror minima of equal J (docs/model.md).
    for stem in [
        "jgcd-figure4a",
        "jgcd-figure4b",
        "jgcd-figure4c",
        "jgcd-figure4d",
        "jgcd-simulation-90deg-mu100",
        "acc-fixed-mu0",
        "acc-fixed-mu1000",
    ] {
        let scene = Scene::load(&scene(stem)).unwrap();
        let case = cost::cost_case(&scene, 1).unwrap();
        let (_, map) = cost::render(&case, (480, 440)).unwrap();
        let (i, j) = map.argmin().expect("a feasible pixel");
        let p = map.frame.centre(i, j);
        let (opt, j_opt) = case.rotation_point.unwrap();
        let cell = map.frame.scale;
        assert!(
            (p[0] - opt[0]).abs() <= cell * 1.0001 && (p[1] - opt[1]).abs() <= cell * 1.0001,
            "{stem}: least pixel at ({:.2}, {:.2}), optimum at ({:.2}, {:.2}), cell {cell:.2} m",
            p[0],
            p[1],
            opt[0],
            opt[1]
        );
        // And no pixel is better than the optimum (beyond rounding).
        let least = map.values[j * map.width + i];
        assert!(least >= j_opt - 1e-9 * j_opt.abs().max(1.0), "{stem}");
    }
}

#[test]
fn cost_figure4a_snapshot() {
    let dir = root().join("tests/snapshots/figures");
    let scene = Scene::load(&scene("jgcd-figure4a")).unwrap();
    let case = cost::cost_case(&scene, 1).unwrap();
    let (img, _) = cost::render(&case, (480, 440)).unwrap();
    let rgba = image::RgbaImage::from_fn(img.width, img.height, |x, y| {
        let k = 3 * (y * img.width + x) as usize;
        image::Rgba([img.rgb[k], img.rgb[k + 1], img.rgb[k + 2], 255])
    });
    let tol = Tolerance {
        channel_threshold: CHANNEL_TOLERANCE,
        max_differing_pixels: (PIXEL_BUDGET * (img.width * img.height) as f64) as usize,
    };
    check_snapshot(&dir, "cost_figure4a", &rgba, tol).unwrap_or_else(|e| panic!("{e}"));
}

fn assert_clean_failure(args: &[&str], status: i32, needle: &str) {
    let o = pivot(args);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(status), "{args:?}: {err}");
    assert!(err.contains(needle), "{args:?}: {err}");
    assert!(!err.contains("panicked"), "{args:?}: {err}");
}

#[test]
fn bad_input_is_a_clear_error() {
    let out = tmp("never.png");
    let out_s = out.to_str().unwrap();
    let s = scene("jgcd-figure4a");
    let s = s.to_str().unwrap();
    assert_clean_failure(
        &["figure", "cost", "no/such/scene.toml", "--out", out_s],
        2,
        "no/such/scene.toml",
    );
    assert_clean_failure(
        &["figure", "paths", "no/such/scene.toml", "--out", out_s],
        2,
        "no/such/scene.toml",
    );
    assert_clean_failure(
        &["figure", "fuel", s, "no/such/scene.toml", "--out", out_s],
        2,
        "no/such/scene.toml",
    );
    assert_clean_failure(
        &["figure", "cost", s, "--out", "/no/such/folder/x.png"],
        1,
        "does not exist",
    );
    let dir = tmp("a-folder");
    std::fs::create_dir_all(&dir).unwrap();
    assert_clean_failure(
        &["figure", "cost", s, "--out", dir.to_str().unwrap()],
        1,
        "is a folder",
    );
    assert_clean_failure(
        &["figure", "cost", s, "--out", out_s, "--rotation", "2"],
        2,
        "--rotation 2",
    );
    assert_clean_failure(
        &["figure", "cost", s, "--out", out_s, "--size", "big"],
        2,
        "WIDTHxHEIGHT",
    );
    assert_clean_failure(
        &["figure", "fuel", s, "--out", out_s, "--mu", "0,x"],
        2,
        "mu must be a number",
    );
    assert_clean_failure(
        &[
            "figure",
            "all",
            "--out",
            tmp("all-bad").to_str().unwrap(),
            "--scenes",
            "no/such/dir",
        ],
        2,
        "no/such/dir",
    );
    assert!(!out.exists());
}

/// Both kinds of infeasible point are told apart: t_f too short (far from the formation) and a
/// tank that would run dry (SC2 with 0.6 g of fuel, JGCD Figure 4 (c) otherwise).
#[test]
fn cost_map_tells_the_infeasible_kinds_apart() {
    let text = std::fs::read_to_string(scene("jgcd-figure4c"))
        .unwrap()
        .replace("fuel = 0.01", "fuel = 0.0006");
    let scene = Scene::parse(&text, "dry.toml").unwrap();
    let case = cost::cost_case(&scene, 1).unwrap();
    let (img, map) = cost::render(&case, (400, 380)).unwrap();
    assert_eq!((img.width, img.height), (400, 380));
    let count = |k: Option<cost::Infeasible>| map.infeasible.iter().filter(|&&x| x == k).count();
    let (ok, short, dry) = (
        count(None),
        count(Some(cost::Infeasible::TooShort)),
        count(Some(cost::Infeasible::TankDry)),
    );
    assert!(ok > 100 && short > 100 && dry > 100, "{ok} {short} {dry}");
    // Every feasible pixel has a finite J, every other one +infinity.
    for (v, why) in map.values.iter().zip(&map.infeasible) {
        assert_eq!(v.is_finite(), why.is_none());
    }
    let (i, j) = map.argmin().unwrap();
    assert!(map.values[j * map.width + i].is_finite());
}

/// `pivot figure campaign`: the figure's series are the campaign's fuel after each retarget, its
/// marks name the tank that reached the reserve, and the PNG is written whole at the asked size.
#[test]
fn campaign_figure_draws_the_campaigns_fuel_and_lifetimes() {
    use pivot::figure::campaign::{CampaignFigure, render};
    let path = scene("campaign-low-fuel-sc3");
    let sc = Scene::load(&path).unwrap();
    let result = sc.run_campaign(None, &|| {}).unwrap();
    let fig = CampaignFigure::new(&sc.name, &result);
    assert_eq!(fig.reserve, 0.01);
    assert_eq!(fig.names, ["SC1", "SC2", "SC3", "SC4"]);
    assert_eq!(fig.runs.len(), result.runs.len());
    for (f, run) in fig.runs.iter().zip(&result.runs) {
        assert_eq!(f.strategy, run.strategy);
        assert_eq!(f.completed, run.completed());
        for i in 0..4 {
            assert_eq!(f.fuel[i].len(), run.completed() + 1);
            assert_eq!(f.fuel[i][0], run.fuel_initial[i]);
            assert_eq!(*f.fuel[i].last().unwrap(), run.fuel_final[i]);
            for (k, r) in run.retargets.iter().enumerate() {
                assert_eq!(f.fuel[i][k + 1], r.fuel_after[i]);
            }
        }
        let e = run.exhausted.as_ref().unwrap();
        assert_eq!(
            fig.exhaustion_label(f).unwrap(),
            format!("{} at retarget {}", e.name, e.at_retarget)
        );
        assert_eq!(e.at_retarget, run.completed() + 1);
    }
    // The figure's lifetimes are `pivot campaign`'s: 370, 308 and 861 retargets.
    let lifetimes: Vec<usize> = fig.runs.iter().map(|r| r.completed).collect();
    assert_eq!(lifetimes, [370, 308, 861]);
    assert_eq!(
        fig.exhaustion_label(&fig.runs[0]).unwrap(),
        "SC3 at retarget 371"
    );
    // The 150-target survey's equalised tanks stay on one line (0.46 g apart at the end), the
    // centroid's do not; the caption says so.
    let survey = Scene::load(&scene("campaign-table1-150")).unwrap();
    let survey = CampaignFigure::new(&survey.name, &survey.run_campaign(None, &|| {}).unwrap());
    let by = |s: &str| {
        survey
            .runs
            .iter()
            .find(|r| r.strategy.as_str() == s)
            .unwrap()
    };
    assert!(survey.tanks_coincide(by("equalised")));
    assert!(!survey.tanks_coincide(by("centroid")));
    let img = render(&fig, (900, 600)).unwrap();
    assert_eq!((img.width, img.height), (900, 600));

    // A folder of its own: the other tests write their figures beside each other, each through
    // its own temporary file, at the same time.
    let out = common::temp_dir("figures-campaign").join("campaign.png");
    check_command(
        &[
            "figure",
            "campaign",
            path.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
            "--size",
            "900x600",
        ],
        &out,
        (900, 600),
        8,
    );
    // Written through a temporary file and a rename: nothing else is left in the folder.
    let left: Vec<_> = std::fs::read_dir(out.parent().unwrap())
        .unwrap()
        .filter_map(|e| e.ok())
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .filter(|n| n.starts_with('.') || n.contains("tmp"))
        .collect();
    assert!(left.is_empty(), "{left:?}");
}

#[test]
fn campaign_figure_bad_input_is_a_clear_error() {
    let out = tmp("never-campaign.png");
    let out_s = out.to_str().unwrap();
    let plain = scene("jgcd-figure4a");
    let campaign = scene("campaign-acc-planar");
    assert_clean_failure(
        &[
            "figure",
            "campaign",
            plain.to_str().unwrap(),
            "--out",
            out_s,
        ],
        2,
        "campaign: the scene has no [campaign] table",
    );
    assert_clean_failure(
        &["figure", "campaign", "no/such/scene.toml", "--out", out_s],
        2,
        "no/such/scene.toml",
    );
    assert_clean_failure(
        &[
            "figure",
            "campaign",
            campaign.to_str().unwrap(),
            "--out",
            out_s,
            "--size",
            "10x10",
        ],
        2,
        "--size",
    );
    assert_clean_failure(
        &[
            "figure",
            "campaign",
            campaign.to_str().unwrap(),
            "--out",
            "/no/such/folder/c.png",
        ],
        1,
        "does not exist",
    );
    assert!(!out.exists());
}

#[test]
fn montecarlo_figure_of_a_campaign_draws_the_lifetimes_pivot_montecarlo_prints() {
    use pivot::figure::montecarlo::campaign::{flights, render};
    let path = scene("montecarlo-campaign-acc-planar");
    let path_s = path.to_str().unwrap();
    let sc = Scene::load(&path).unwrap();
    let fig = flights(&sc, Some(8)).unwrap();
    assert!(
        fig.title
            .ends_with(": campaign Monte Carlo, 8 runs, seed 1"),
        "{}",
        fig.title
    );
    assert_eq!(fig.names, ["SC1", "SC2", "SC3", "SC4"]);
    let o = pivot(&["montecarlo", path_s, "--runs", "8", "--json"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let json: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let printed = json["campaign"].as_array().unwrap();
    assert_eq!(printed.len(), fig.strategies.len());
    for (s, p) in fig.strategies.iter().zip(printed) {
        assert_eq!(p["strategy"], s.strategy.as_str());
        assert_eq!(s.runs.len(), 8);
        assert_eq!(p["nominal_lifetime"], s.nominal_lifetime);
        assert_eq!(p["nominal_closed_loop_lifetime"], s.nominal.completed);
        let life: Vec<f64> = s.lifetimes().iter().map(|&l| l as f64).collect();
        let sorted = {
            let mut v = life.clone();
            v.sort_by(f64::total_cmp);
            v
        };
        // The figure's runs are the printed job's: the same extremes, percentiles and mean.
        let stats = &p["lifetime"];
        assert_eq!(stats["min"], sorted[0]);
        assert_eq!(stats["max"], sorted[7]);
        assert_eq!(stats["p5"], sorted[0]);
        assert_eq!(stats["p50"], sorted[3]);
        assert_eq!(stats["mean"], life.iter().sum::<f64>() / 8.0);
        let total: f64 = s.runs.iter().map(|l| l.fuel_used_total()).sum::<f64>() / 8.0;
        let printed_total = p["fuel_used_total"]["mean"].as_f64().unwrap();
        assert!(
            (total - printed_total).abs() <= 1e-12 * total,
            "{total} {printed_total}"
        );
        // Censored runs are exactly those that flew the whole nominal list.
        let censored = s.runs.iter().filter(|l| l.censored()).count();
        assert_eq!(p["censored"], censored);
        for l in &s.runs {
            assert!(l.completed <= s.nominal_lifetime);
            assert_eq!(l.censored(), l.completed == s.nominal_lifetime);
            assert_eq!(l.fuel_used.len(), 4);
            assert!(l.fuel_used.iter().all(|f| f.is_finite() && *f > 0.0));
        }
    }
    // Lifetimes of this scene at 8 runs, seed 1 (centroid, min-fuel, equalised).
    let censored: Vec<usize> = fig
        .strategies
        .iter()
        .map(|s| s.summary().censored)
        .collect();
    assert_eq!(censored, [4, 3, 8]);
    let img = render(&fig, (900, 600)).unwrap();
    assert_eq!((img.width, img.height), (900, 600));

    let out = tmp("montecarlo-campaign.png");
    let out_s = out.to_str().unwrap();
    let args = [
        "figure",
        "montecarlo",
        path_s,
        "--runs",
        "8",
        "--size",
        "900x600",
    ];
    check_command(
        &[&args[..], &["--out", out_s]].concat(),
        &out,
        (900, 600),
        8,
    );
    assert!(std::fs::metadata(&out).unwrap().len() > 0);
    let compare = [&args[..], &["--out", out_s, "--compare"]].concat();
    assert_clean_failure(&compare, 2, "drop --compare");
}
