//! Arbitrary UTF-8 to `Scene::parse`; a scene that parses and is small is planned too. Neither may
//! panic; an error must be one line that names the file.
#![no_main]

use libfuzzer_sys::fuzz_target;
use pivot::scene::Scene;

fuzz_target!(|text: &str| {
    match Scene::parse(text, "fuzz.toml") {
        Ok(mut scene) => {
            if scene.spacecraft.len() > 16 || scene.rotations.len() > 8 {
                return;
            }
            // Cap the dynamic point's integration so that one input stays fast.
            let integration = &mut scene.simulation.integration;
            integration.steps = integration.steps.min(2_000);
            integration.sample_every = integration.sample_every.min(integration.steps);
            if let Err(e) = scene.plan(&mut |_| {}) {
                check(&e.to_string());
            }
        }
        Err(e) => check(&e.to_string()),
    }
});

fn check(shown: &str) {
    assert!(shown.starts_with("fuzz.toml: "), "{shown:?}");
    assert!(!shown.contains('\n'), "{shown:?}");
}
