//! `pivot figure all`: every figure of every case the papers show, from the shipped scenes.

use std::path::{Path, PathBuf};

use super::error::{FigureError, load_scene};
use super::fuel::Quantity;
use super::image::Image;
use super::{cost, fuel, paths};
use crate::scene::Scene;

/// Which figure of which paper a job stands for.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum PaperFigure {
    /// JGCD Figures 4 and 5: J over the plane.
    JgcdFigures4And5,
    /// A cost map the papers do not show.
    CostMap,
    /// JGCD Figure 6: fuel used.
    JgcdFigure6,
    /// ACC Figure 2: fuel left at the fixed point.
    AccFigure2,
    /// ACC Figure 3: the dynamic point's paths.
    AccFigure3,
    /// ACC Figure 4: fuel left with the dynamic point.
    AccFigure4,
    /// Paths about the fixed point (ACC section 3), not a figure of the papers.
    FixedPointPaths,
}

impl PaperFigure {
    pub fn as_str(self) -> &'static str {
        match self {
            PaperFigure::JgcdFigures4And5 => "JGCD Figures 4 and 5",
            PaperFigure::CostMap => "J over the plane (not in the papers)",
            PaperFigure::JgcdFigure6 => "JGCD Figure 6",
            PaperFigure::AccFigure2 => "ACC Figure 2",
            PaperFigure::AccFigure3 => "ACC Figure 3",
            PaperFigure::AccFigure4 => "ACC Figure 4",
            PaperFigure::FixedPointPaths => "the fixed point (ACC section 3)",
        }
    }
}

/// One figure to make.
pub enum Job {
    /// The cost map of rotation 1 of a scene.
    Cost {
        scene: &'static str,
        figure: PaperFigure,
    },
    /// Bars of several scenes side by side.
    Fuel {
        name: &'static str,
        scenes: &'static [&'static str],
        quantity: Quantity,
        figure: PaperFigure,
    },
    /// The top view of a scene's paths.
    Paths {
        scene: &'static str,
        figure: PaperFigure,
    },
}

impl Job {
    /// The PNG's file name.
    pub fn file_name(&self) -> String {
        match self {
            Job::Cost { scene, .. } => format!("cost-{scene}.png"),
            Job::Fuel { name, .. } => format!("fuel-{name}.png"),
            Job::Paths { scene, .. } => format!("paths-{scene}.png"),
        }
    }

    /// Which figure of which paper it stands for.
    pub fn paper_figure(&self) -> &'static str {
        match self {
            Job::Cost { figure, .. } | Job::Fuel { figure, .. } | Job::Paths { figure, .. } => {
                figure.as_str()
            }
        }
    }
}

/// Every figure, in the order of the papers.
pub const JOBS: &[Job] = &[
    Job::Cost {
        scene: "jgcd-figure4a",
        figure: PaperFigure::JgcdFigures4And5,
    },
    Job::Cost {
        scene: "jgcd-figure4b",
        figure: PaperFigure::JgcdFigures4And5,
    },
    Job::Cost {
        scene: "jgcd-figure4c",
        figure: PaperFigure::JgcdFigures4And5,
    },
    Job::Cost {
        scene: "jgcd-figure4d",
        figure: PaperFigure::JgcdFigures4And5,
    },
    Job::Cost {
        scene: "jgcd-simulation-90deg-mu100",
        figure: PaperFigure::CostMap,
    },
    Job::Fuel {
        name: "jgcd-simulation-90deg",
        scenes: &[
            "jgcd-simulation-90deg-mu0",
            "jgcd-simulation-90deg-mu100",
            "jgcd-simulation-90deg-mu1e5",
        ],
        quantity: Quantity::Used,
        figure: PaperFigure::JgcdFigure6,
    },
    Job::Fuel {
        name: "jgcd-random-15",
        scenes: &[
            "jgcd-random-15-mu0",
            "jgcd-random-15-mu100",
            "jgcd-random-15-mu1e5",
        ],
        quantity: Quantity::Used,
        figure: PaperFigure::JgcdFigure6,
    },
    Job::Cost {
        scene: "acc-fixed-mu0",
        figure: PaperFigure::CostMap,
    },
    Job::Cost {
        scene: "acc-fixed-mu1e5",
        figure: PaperFigure::CostMap,
    },
    Job::Fuel {
        name: "acc-fixed",
        scenes: &[
            "acc-fixed-mu0",
            "acc-fixed-mu1000",
            "acc-fixed-mu3000",
            "acc-fixed-mu1e5",
        ],
        quantity: Quantity::Left,
        figure: PaperFigure::AccFigure2,
    },
    Job::Paths {
        scene: "acc-fixed-mu0",
        figure: PaperFigure::FixedPointPaths,
    },
    Job::Paths {
        scene: "acc-fixed-mu1e5",
        figure: PaperFigure::FixedPointPaths,
    },
    Job::Paths {
        scene: "acc-dynamic-a",
        figure: PaperFigure::AccFigure3,
    },
    Job::Paths {
        scene: "acc-dynamic-b",
        figure: PaperFigure::AccFigure3,
    },
    Job::Paths {
        scene: "acc-dynamic-c",
        figure: PaperFigure::AccFigure3,
    },
    Job::Paths {
        scene: "acc-dynamic-d",
        figure: PaperFigure::AccFigure3,
    },
    Job::Fuel {
        name: "acc-dynamic",
        scenes: &[
            "acc-dynamic-a",
            "acc-dynamic-b",
            "acc-dynamic-c",
            "acc-dynamic-d",
        ],
        quantity: Quantity::Left,
        figure: PaperFigure::AccFigure4,
    },
];

fn scene(dir: &Path, stem: &str) -> Result<Scene, FigureError> {
    load_scene(&dir.join(format!("{stem}.toml")))
}

/// Renders one job from the scenes in `scenes`.
pub fn render(job: &Job, scenes: &Path) -> Result<Image, FigureError> {
    match job {
        Job::Cost { scene: s, .. } => {
            let case = cost::cost_case(&scene(scenes, s)?, 1)?;
            Ok(cost::render(&case, cost::DEFAULT_SIZE)?.0)
        }
        Job::Fuel {
            scenes: list,
            quantity,
            ..
        } => {
            let loaded: Vec<Scene> = list
                .iter()
                .map(|s| scene(scenes, s))
                .collect::<Result<_, _>>()?;
            let cases = fuel::cases(&loaded, &[])?;
            fuel::render(
                &cases,
                *quantity,
                &fuel::default_title(&cases),
                fuel::DEFAULT_SIZE,
            )
        }
        Job::Paths { scene: s, .. } => {
            let sc = scene(scenes, s)?;
            let plan = sc.plan(&mut |_| {})?;
            paths::render(&sc, &plan, paths::DEFAULT_SIZE)
        }
    }
}

/// Writes every figure into `out` (created if missing); returns the files written.
pub fn all(scenes: &Path, out: &Path) -> Result<Vec<PathBuf>, FigureError> {
    if !scenes.is_dir() {
        return Err(FigureError::NoScenes {
            path: scenes.to_path_buf(),
        });
    }
    std::fs::create_dir_all(out).map_err(|e| FigureError::Write {
        path: out.to_path_buf(),
        message: e.to_string(),
    })?;
    let mut written = Vec::new();
    for job in JOBS {
        let path = out.join(job.file_name());
        let img = render(job, scenes)?;
        img.write_png(&path)?;
        written.push(path);
    }
    Ok(written)
}
