//! The layering of docs/architecture.md, checked on the source: each module imports only the
//! modules the page allows, and the core imports nothing of the GPU, window or image stack.

use std::collections::BTreeSet;
use std::path::Path;

mod common;

/// Each module and the modules of pivot it may import (the table of docs/architecture.md).
const LAYERS: &[(&str, &[&str])] = &[
    ("limits", &[]),
    ("format", &[]),
    ("output", &[]),
    ("sim", &[]),
    ("scene", &["sim", "limits"]),
    ("report", &["sim", "scene", "limits"]),
    ("campaign_report", &["sim", "scene"]),
    ("montecarlo_report", &["sim", "scene"]),
    ("export", &["sim", "scene", "limits"]),
    ("figure", &["sim", "scene", "format", "limits", "output"]),
    ("render", &["sim", "limits", "format", "output"]),
    ("render_setup", &["render", "scene"]),
    (
        "viewer",
        &[
            "render",
            "render_setup",
            "scene",
            "sim",
            "limits",
            "output",
            "format",
        ],
    ),
    (
        "cli",
        &[
            "scene",
            "figure",
            "render",
            "output",
            "viewer",
            "montecarlo_report",
        ],
    ),
    (
        "render_job",
        &[
            "cli",
            "render_setup",
            "render",
            "output",
            "scene",
            "sim",
            "limits",
        ],
    ),
];

/// External crates the numeric and data layers must not use.
const FRONT_END: &[&str] = &["wgpu", "egui", "winit", "image", "plotters", "glam"];

/// The Rust sources of module `m` (`src/m.rs` or everything under `src/m/`).
fn sources(m: &str) -> Vec<String> {
    let src = common::root().join("src");
    let file = src.join(format!("{m}.rs"));
    let mut out = Vec::new();
    if file.is_file() {
        out.push(std::fs::read_to_string(file).unwrap());
    }
    collect(&src.join(m), &mut out);
    assert!(!out.is_empty(), "no sources for module {m}");
    out
}

fn collect(dir: &Path, out: &mut Vec<String>) {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return;
    };
    for e in entries {
        let p = e.unwrap().path();
        if p.is_dir() {
            collect(&p, out);
        } else if p.extension().is_some_and(|x| x == "rs") {
            out.push(std::fs::read_to_string(p).unwrap());
        }
    }
}

/// The modules of pivot that `text` names as `crate::NAME`.
fn crate_imports(text: &str) -> BTreeSet<String> {
    text.match_indices("crate::")
        .map(|(i, _)| {
            text[i + 7..]
                .chars()
                .take_while(|c| c.is_ascii_alphanumeric() || *c == '_')
                .collect()
        })
        .collect()
}

#[test]
fn each_module_imports_only_what_the_architecture_allows() {
    let known: BTreeSet<&str> = LAYERS.iter().map(|(m, _)| *m).collect();
    for (m, allowed) in LAYERS {
        for text in sources(m) {
            for used in crate_imports(&text) {
                if used == *m || !known.contains(used.as_str()) {
                    continue;
                }
                assert!(
                    allowed.contains(&used.as_str()),
                    "src/{m} imports crate::{used}, which docs/architecture.md does not allow"
                );
            }
        }
    }
}

#[test]
fn the_core_and_the_data_layers_use_no_front_end_crate() {
    for m in ["sim", "scene", "report", "limits", "format", "export"] {
        for text in sources(m) {
            for line in text.lines().map(str::trim) {
                for ext in FRONT_END {
                    assert!(
                        !(line.starts_with(&format!("use {ext}::"))
                            || line.contains(&format!(" {ext}::"))),
                        "src/{m} uses {ext}: {line}"
                    );
                }
            }
        }
    }
}

#[test]
fn every_module_of_the_library_has_a_layer() {
    let lib = std::fs::read_to_string(common::root().join("src/lib.rs")).unwrap();
    for line in lib.lines() {
        if let Some(m) = line
            .strip_prefix("pub mod ")
            .and_then(|l| l.strip_suffix(';'))
        {
            assert!(
                LAYERS.iter().any(|(n, _)| *n == m),
                "src/lib.rs declares `{m}`, which docs/architecture.md and this test do not place"
            );
        }
    }
}
