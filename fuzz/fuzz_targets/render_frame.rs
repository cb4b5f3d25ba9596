//! Arbitrary render options (size, camera angles, distance, field of view, top view, MSAA) and an
//! arbitrary time, through `RenderOverrides::options` and, where they are accepted,
//! `Frame::build` of a small scene's plan: no device is needed. Nothing may panic; a refused
//! option is one line; an accepted one builds a frame whose labels show no `inf` or `NaN` and
//! whose bodies lie at finite screen positions.
#![no_main]

use libfuzzer_sys::fuzz_target;
use pivot::render::{Frame, SceneStatics, ViewTarget};
use pivot::jobs::RenderOverrides;
use pivot::scene::Scene;
use pivot::sim::snapshot::Timeline;

thread_local! {
    /// The shipped default scene and its planned timeline, built once.
    static FIXTURE: (Scene, Box<dyn Timeline>) = {
        let scene = Scene::default_scene();
        let plan = scene.plan(&mut |_| {}).expect("the default scene plans");
        let timeline = scene.timeline(plan, false);
        (scene, timeline)
    };
}

/// Reads numbers from the fuzzer's bytes (zeros once they run out).
struct Bytes<'a>(&'a [u8]);

impl Bytes<'_> {
    fn take<const N: usize>(&mut self) -> [u8; N] {
        let mut out = [0u8; N];
        let n = N.min(self.0.len());
        out[..n].copy_from_slice(&self.0[..n]);
        self.0 = &self.0[n..];
        out
    }
    fn flag(&mut self) -> bool {
        self.take::<1>()[0] & 1 == 1
    }
    fn f64(&mut self) -> Option<f64> {
        self.flag().then(|| f64::from_le_bytes(self.take()))
    }
    fn size(&mut self) -> Option<(u32, u32)> {
        self.flag().then(|| {
            let w = u16::from_le_bytes(self.take()) as u32;
            let h = u16::from_le_bytes(self.take()) as u32;
            (w, h)
        })
    }
}

fuzz_target!(|data: &[u8]| FIXTURE.with(|(scene, timeline)| one(scene, timeline.as_ref(), data)));

fn one(scene: &Scene, timeline: &dyn Timeline, data: &[u8]) {
    let mut b = Bytes(data);
    let overrides = RenderOverrides {
        size: b.size(),
        azimuth_deg: b.f64(),
        elevation_deg: b.f64(),
        distance: b.f64(),
        fov_deg: b.f64(),
        top_view: b.flag().then(|| b.flag()),
        msaa: b.flag().then(|| b.flag()),
        backend: None,
    };
    let t = b.f64().unwrap_or(0.0);
    let options = match overrides.options(scene) {
        Ok(o) => o,
        Err(e) => {
            let shown = e.to_string();
            assert!(!shown.contains('\n') && !shown.is_empty(), "{shown:?}");
            return;
        }
    };
    // Frames are only built at small sizes here: the layout scales with the size, the cost too.
    let size = (options.width.min(1024), options.height.min(1024));
    let statics = SceneStatics::new(timeline);
    let t = if t.is_finite() { t.clamp(0.0, statics.duration) } else { 0.0 };
    let snap = timeline.snapshot(t);
    let view = ViewTarget::framed(
        &statics,
        &options.camera,
        &options.layers,
        size,
        options.camera_move,
    );
    let frame = Frame::build(&statics, &snap, &view, &options.layers);
    for label in &frame.labels {
        let words = label.text.split(|c: char| !c.is_alphanumeric());
        assert!(words.clone().all(|w| w != "inf" && w != "NaN"), "{:?}", label.text);
    }
    for body in &frame.bodies {
        assert!(format!("{body:?}").find("NaN").is_none(), "{body:?}");
    }
}
