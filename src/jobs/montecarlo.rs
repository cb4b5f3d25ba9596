//! A Monte Carlo job: the plan (or each strategy's campaign) flown many times with drawn errors,
//! whole or as one shard; and the merge of shards.

use std::ops::Range;
use std::path::PathBuf;

use serde_json::Value;

use super::error::{JobError, Opt};
use super::files::{check_writable, write_atomic};
use super::plan::PlanJob;
use super::progress::{Progress, Stage};
use crate::limits::{MC_RUNS, MC_SHARDS};
use crate::output::CooperativeStop;
use crate::report::merge;
use crate::report::montecarlo::{
    self as mr, CampaignMonteCarlo, CampaignSetup, CompareEntry, ComparedPoint, JobHeader,
    MonteCarloOutcome, MonteCarloResult,
};
use crate::scene::Scene;
use crate::sim::engine::Dynamics;
use crate::sim::engine::pulses::flies_pulses;
use crate::sim::model::Model;
use crate::sim::montecarlo::campaign::{
    CampaignFlights, fly_campaign_nominal_until, fly_campaign_runs,
};
use crate::sim::montecarlo::{
    MonteCarloSpec, RunRecord, choice_settings, fly_nominal, fly_runs, shard_range,
};
use crate::sim::orbit::Environment;
use crate::sim::plan::ManeuverPlan;

/// Shard `index` of `count` (1 <= index <= count): the runs floor((K-1) runs / N) to
/// floor(K runs / N) - 1.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Shard {
    pub index: u64,
    pub count: u64,
}

impl Shard {
    /// `K/N` as the command line writes it, checked.
    pub fn parse(text: &str) -> Result<Shard, JobError> {
        let bad = |why: String| JobError::option(Opt::Shard, text, why);
        let (k, n) = text
            .split_once('/')
            .and_then(|(k, n)| Some((k.trim().parse::<u64>().ok()?, n.trim().parse::<u64>().ok()?)))
            .ok_or_else(|| bad("expected K/N, two whole numbers, e.g. 1/4".into()))?;
        Shard::new(k, n).map_err(bad)
    }

    /// Shard `index` of `count`, checked; the error is what is allowed, for the caller to
    /// name the value as its front end spells it.
    pub fn new(index: u64, count: u64) -> Result<Shard, String> {
        MC_SHARDS
            .check(count)
            .map_err(|r| format!("N (the number of shards) allowed: {r}"))?;
        if !(1..=count).contains(&index) {
            return Err(format!("K (this shard) allowed: 1 to N ({count})"));
        }
        Ok(Shard { index, count })
    }
}

/// `pivot montecarlo`: runs and seed (default: the scene's), one shard or the whole job, the
/// rotation-point choices compared, the per-run CSV.
#[derive(Clone, Debug, Default)]
pub struct MonteCarloJob {
    pub runs: Option<u64>,
    pub seed: Option<u64>,
    pub shard: Option<Shard>,
    pub compare: bool,
    pub csv: Option<PathBuf>,
}

impl MonteCarloJob {
    /// The options checked before any work: runs, shard with compare, the CSV's folder.
    pub fn check(&self) -> Result<(), JobError> {
        if self.compare
            && let Some(s) = self.shard
        {
            let why = "--compare flies whole jobs only (merge reads no comparison)";
            return Err(JobError::option(
                Opt::Shard,
                format!("{}/{}", s.index, s.count),
                why,
            ));
        }
        if let Some(r) = self.runs {
            MC_RUNS
                .check(r)
                .map_err(|a| JobError::option(Opt::Runs, r, format!("allowed: {a}")))?;
        }
        if let Some(p) = &self.csv {
            check_writable(p)?;
        }
        Ok(())
    }

    /// Flies the job and writes its CSV. `stop` ends it early after the runs in progress: the
    /// outcome then covers the runs done, and the second value is the error that says how
    /// many (to report after the outcome).
    pub fn run(
        &self,
        scene: &Scene,
        stop: &CooperativeStop,
        progress: &dyn Progress,
    ) -> Result<(MonteCarloOutcome, Option<JobError>), JobError> {
        self.check()?;
        let mut spec = scene.montecarlo;
        spec.runs = self.runs.unwrap_or(spec.runs);
        spec.seed = self.seed.unwrap_or(spec.seed);
        let range = self
            .shard
            .map_or(0..spec.runs, |s| shard_range(spec.runs, s.index, s.count));
        let shard = self.shard.map(|s| (s.index, s.count));
        let outcome = match scene.campaign {
            Some(_) => MonteCarloOutcome::Campaign(Box::new(CampaignMonteCarlo {
                shard,
                ..self.fly_campaign(scene, &spec, range.clone(), stop, progress)?
            })),
            None => MonteCarloOutcome::Plain(Box::new(MonteCarloResult {
                shard,
                ..self.fly(scene, &spec, range.clone(), stop, progress)?
            })),
        };
        if let Some(p) = &self.csv {
            write_atomic(p, |w| match &outcome {
                MonteCarloOutcome::Plain(job) => mr::write_runs_csv(job, w),
                MonteCarloOutcome::Campaign(job) => mr::write_campaign_csv(job, w),
            })?;
        }
        let done = match &outcome {
            MonteCarloOutcome::Plain(job) => job.records.len(),
            MonteCarloOutcome::Campaign(job) => job.records.len(),
        };
        let stopped = stop.signal().map(|signal| JobError::Interrupted {
            signal,
            done,
            of: range.end - range.start,
        });
        Ok((outcome, stopped))
    }

    fn fly(
        &self,
        scene: &Scene,
        spec: &MonteCarloSpec,
        range: Range<u64>,
        stop: &CooperativeStop,
        progress: &dyn Progress,
    ) -> Result<MonteCarloResult, JobError> {
        let plan = PlanJob.run(scene, progress)?;
        let options = scene.simulation_options();
        let nominal = fly_nominal(&plan, &options, spec.dynamics);
        // The free-space plan of the same scene, flown in free space and in its dynamics.
        let (nominal_free_space, free_space_plan) = if scene.environment.is_free() {
            let free = match spec.dynamics {
                Dynamics::Free => nominal.clone(),
                _ => fly_nominal(&plan, &options, Dynamics::Free),
            };
            (free, None)
        } else {
            let mut free_scene = scene.clone();
            free_scene.plan.environment = Environment::FREE;
            let free_plan = PlanJob.run(&free_scene, progress)?;
            (
                fly_nominal(&free_plan, &options, Dynamics::Free),
                Some(fly_nominal(&free_plan, &options, spec.dynamics)),
            )
        };
        let nominal_throttled = flies_pulses(&plan.spacecraft)
            .then(|| fly_nominal(&plan, &options.throttled(), spec.dynamics));
        progress.begin(Stage::Runs, Some(range.end - range.start));
        let tick = || progress.advance(1);
        let records = fly_runs(&plan, &options, spec, range.clone(), stop.flag(), &tick);
        let compare = match self.compare {
            true => compare(scene, (&plan, &records), spec, range, stop, progress)?,
            false => Vec::new(),
        };
        progress.end();
        Ok(MonteCarloResult {
            header: JobHeader::new(scene, spec.seed, spec.runs),
            records,
            nominal,
            nominal_free_space,
            free_space_plan,
            nominal_throttled,
            shard: None,
            compare,
        })
    }

    /// A scene with `[campaign]`: each strategy's campaign planned once, then every run flies
    /// each strategy's retargets in closed loop with the same drawn errors.
    fn fly_campaign(
        &self,
        scene: &Scene,
        spec: &MonteCarloSpec,
        range: Range<u64>,
        stop: &CooperativeStop,
        progress: &dyn Progress,
    ) -> Result<CampaignMonteCarlo, JobError> {
        if self.compare {
            let why = "a campaign flies each of its strategies already; drop --compare";
            return Err(JobError::option(
                Opt::Compare,
                format!("with {}", scene.file),
                why,
            ));
        }
        let result = scene.run_campaign(None, &|| {})?;
        let flights = CampaignFlights::new(&result, &scene.plan);
        let options = scene.simulation_options();
        // The nominal flights are a whole campaign each: a stop during them ends the job with
        // no run done and nothing written.
        let Some(nominal) =
            fly_campaign_nominal_until(&flights, &options, spec.dynamics, stop.flag())
        else {
            return Err(JobError::Interrupted {
                signal: stop.signal().unwrap_or(2),
                done: 0,
                of: range.end - range.start,
            });
        };
        let setup = CampaignSetup {
            strategies: result.runs.iter().map(|r| r.strategy).collect(),
            nominal_lifetime: flights.flights.iter().map(|f| f.nominal_lifetime).collect(),
            reserve: flights.reserve,
            nominal,
        };
        progress.begin(Stage::Runs, Some(range.end - range.start));
        let tick = || progress.advance(1);
        let records = fly_campaign_runs(&flights, &options, spec, range, stop.flag(), &tick);
        progress.end();
        Ok(CampaignMonteCarlo {
            header: mr::campaign_header(scene, spec.seed, spec.runs),
            setup,
            records,
            shard: None,
        })
    }
}

/// `--compare`: the scene's runs again under each rotation-point choice (each planned once),
/// with the same draws: run i's errors depend on (seed, i) alone.
fn compare(
    scene: &Scene,
    (plan, records): (&ManeuverPlan, &[RunRecord]),
    spec: &MonteCarloSpec,
    range: Range<u64>,
    stop: &CooperativeStop,
    progress: &dyn Progress,
) -> Result<Vec<CompareEntry>, JobError> {
    if scene.plan.model == Model::AccDynamic {
        let why = "needs plan.model \"jgcd\" or \"acc-fixed\": the dynamic point is no choice";
        return Err(JobError::option(
            Opt::Compare,
            format!("with {}", scene.file),
            why,
        ));
    }
    let mut plans = Vec::new();
    for (strategy, settings) in choice_settings(&scene.plan, &scene.spacecraft) {
        let mut s = scene.clone();
        s.plan = settings;
        plans.push((strategy, s.plan(&mut |_| {})?));
    }
    progress.set_len((range.end - range.start) * (1 + plans.len() as u64));
    let options = scene.simulation_options();
    let point = |p: &ManeuverPlan| {
        p.rotations
            .first()
            .map_or([0.0; 3], |r| r.rotation_point.into())
    };
    let mut entries = vec![CompareEntry {
        strategy: ComparedPoint::Scene,
        rotation_point: point(plan),
        records: records.to_vec(),
    }];
    let tick = || progress.advance(1);
    entries.extend(plans.iter().map(|(strategy, p)| CompareEntry {
        strategy: ComparedPoint::Choice(*strategy),
        rotation_point: point(p),
        records: fly_runs(p, &options, spec, range.clone(), stop.flag(), &tick),
    }));
    Ok(entries)
}

/// `pivot montecarlo merge`: the shards' `--json` files merged into their job.
pub fn merge_shards(files: &[PathBuf]) -> Result<MonteCarloOutcome, JobError> {
    let mut merger = Merger::default();
    for f in files {
        let text = std::fs::read_to_string(f).map_err(|e| JobError::io(f, "read", e))?;
        let name = f.display().to_string();
        let shard = merge::parse_any_shard(&name, &text)?;
        merger.add(name, shard)?;
    }
    merger.finish()
}

/// The shards' JSON values (a `--shard K/N --json` output parsed, or a part that Python's
/// `Scene.montecarlo(shard=...)` returned), each named for messages, merged into their job;
/// refused as [`merge_shards`] refuses, naming the part and, where shards are missing, which.
pub fn merge_parts(
    parts: impl IntoIterator<Item = (String, Value)>,
) -> Result<MonteCarloOutcome, JobError> {
    let mut merger = Merger::default();
    for (name, value) in parts {
        let shard = merge::shard_of_json(&name, &value)?;
        merger.add(name, shard)?;
    }
    merger.finish()
}

/// The shards read so far, plain or campaign (never both).
#[derive(Default)]
struct Merger {
    plain: Vec<(String, MonteCarloResult)>,
    campaigns: Vec<(String, CampaignMonteCarlo)>,
}

impl Merger {
    fn add(&mut self, name: String, shard: MonteCarloOutcome) -> Result<(), JobError> {
        match shard {
            MonteCarloOutcome::Plain(job) => self.plain.push((name.clone(), *job)),
            MonteCarloOutcome::Campaign(job) => self.campaigns.push((name.clone(), *job)),
        }
        if !self.plain.is_empty() && !self.campaigns.is_empty() {
            let why = "mixes campaign and plain shards; merge the shards of one job";
            return Err(JobError::option(Opt::ShardFile, name, why));
        }
        Ok(())
    }

    fn finish(self) -> Result<MonteCarloOutcome, JobError> {
        if self.campaigns.is_empty() {
            let job = merge::merge(self.plain)?;
            return Ok(MonteCarloOutcome::Plain(Box::new(job)));
        }
        let job = merge::merge_campaign(self.campaigns)?;
        Ok(MonteCarloOutcome::Campaign(Box::new(job)))
    }
}
