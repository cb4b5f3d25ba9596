//! `pivot montecarlo`: the job (its header, the runs it flew, the nominal runs), its summary as a
//! table and as JSON, its runs as CSV, and the merge of shards (docs/montecarlo.md).

use std::fmt::Write as _;
use std::io::Write;

use serde::{Deserialize, Serialize};
use serde_json::{Value, json};

use crate::scene::Scene;
use crate::sim::engine::Dynamics;
use crate::sim::montecarlo::campaign::{CampaignRun, LifetimeSummary};
use crate::sim::montecarlo::{RunRecord, Stats, Summary, paired_difference};

/// What identifies a job: the scene (its name, a fingerprint of its parsed values, its
/// spacecraft), the seed, the runs asked for and the dynamics. Shards merge only if these agree.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct JobHeader {
    pub scene: String,
    pub fingerprint: String,
    pub spacecraft: Vec<String>,
    pub seed: u64,
    pub runs_requested: u64,
    pub dynamics: String,
    pub mean_motion: f64,
}

impl JobHeader {
    pub fn new(scene: &Scene, seed: u64, runs: u64) -> Self {
        let (dynamics, mean_motion) = match scene.montecarlo.dynamics {
            Dynamics::Free => ("free", 0.0),
            Dynamics::Hill { mean_motion } => ("hill", mean_motion),
        };
        JobHeader {
            scene: scene.name.clone(),
            fingerprint: fingerprint(scene),
            spacecraft: scene.spacecraft.iter().map(|s| s.name.clone()).collect(),
            seed,
            runs_requested: runs,
            dynamics: dynamics.into(),
            mean_motion,
        }
    }
}

/// FNV-1a (64 bits) of the scene's parsed values as `Debug` writes them (every f64 exactly):
/// the same for the same scene however its file is spelled or commented.
pub fn fingerprint(scene: &Scene) -> String {
    let text = format!(
        "{:?}|{:?}|{:?}|{:?}|{:?}|{:?}",
        scene.spacecraft,
        scene.rotations,
        scene.plan,
        scene.simulation,
        scene.montecarlo.dispersions,
        scene.montecarlo.dynamics
    );
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for b in text.bytes() {
        h ^= u64::from(b);
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
    format!("{h:016x}")
}

/// The part of shard K of N that merge needs.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ShardPart {
    pub index: u64,
    pub count: u64,
    pub records: Vec<RunRecord>,
}

/// A job's outcome: its header, the runs flown (in run order), the nominal run under the chosen
/// dynamics and in free space, and the shard it was, if any.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Job {
    pub header: JobHeader,
    pub records: Vec<RunRecord>,
    pub nominal: RunRecord,
    pub nominal_free_space: RunRecord,
    pub shard: Option<(u64, u64)>,
    /// `--compare`: the same runs under each rotation-point choice (empty without it).
    #[serde(default)]
    pub compare: Vec<CompareEntry>,
}

/// One rotation-point choice of `--compare`, flown over the same drawn errors as the scene's.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct CompareEntry {
    /// `scene`, `centroid`, `min-fuel` or `equalised`.
    pub strategy: String,
    /// The first rotation's planned point.
    pub rotation_point: [f64; 3],
    pub records: Vec<RunRecord>,
}

fn stats_json(s: &Option<Stats>) -> Value {
    serde_json::to_value(s).unwrap_or(Value::Null)
}

fn per_spacecraft(names: &[String], stats: &[Option<Stats>]) -> Value {
    let rows = names.iter().zip(stats).map(|(name, s)| {
        let mut v = stats_json(s);
        match v.as_object_mut() {
            Some(o) => {
                o.insert("spacecraft".into(), json!(name));
            }
            None => v = json!({ "spacecraft": name }),
        }
        v
    });
    Value::Array(rows.collect())
}

fn record_json(r: &RunRecord) -> Value {
    json!({
        "fuel_used_total": r.fuel_used_total,
        "final_attitude_error_deg": r.final_attitude_error_deg,
        "fuel_used": r.fuel_used,
        "final_position_error": r.final_position_error,
        "max_tracking_error": r.max_tracking_error,
        "dry_at": r.dry_at,
    })
}

/// The summary as one JSON object; a shard's also carries its runs (`shard`) for merge.
pub fn job_json(job: &Job) -> Value {
    let h = &job.header;
    let s = Summary::of(&job.records, h.spacecraft.len());
    let (p, (lo, hi)) = s.p_any_dry();
    let limiting = s.most_often_limiting();
    let mut v = json!({
        "scene": h.scene,
        "runs": s.runs,
        "runs_requested": h.runs_requested,
        "seed": h.seed,
        "dynamics": h.dynamics,
        "mean_motion": h.mean_motion,
        "fuel_used_total": stats_json(&s.fuel_used_total),
        "final_attitude_error_deg": stats_json(&s.final_attitude_error_deg),
        "fuel_used": per_spacecraft(&h.spacecraft, &s.fuel_used),
        "final_position_error": per_spacecraft(&h.spacecraft, &s.final_position_error),
        "max_tracking_error": per_spacecraft(&h.spacecraft, &s.max_tracking_error),
        "p_any_dry": p,
        "p_any_dry_ci95": [lo, hi],
        "dry_runs": h.spacecraft.iter().zip(&s.dry_count)
            .map(|(n, c)| json!({"spacecraft": n, "runs": c})).collect::<Vec<_>>(),
        "most_often_limiting": json!({
            "spacecraft": h.spacecraft.get(limiting),
            "runs": s.limiting_count.get(limiting).copied().unwrap_or(0),
        }),
        "nominal": record_json(&job.nominal),
        "nominal_free_space_fuel_used_total": job.nominal_free_space.fuel_used_total,
        "extra_fuel_vs_free_space": extra_fuel(job),
        "job": h,
    });
    if let (false, Some(o)) = (job.compare.is_empty(), v.as_object_mut()) {
        o.insert("compare".into(), compare_json(job));
    }
    if let (Some((index, count)), Some(o)) = (job.shard, v.as_object_mut()) {
        let part = ShardPart {
            index,
            count,
            records: job.records.clone(),
        };
        o.insert("shard".into(), json!(part));
        o.insert(
            "nominal_runs".into(),
            json!([job.nominal, job.nominal_free_space]),
        );
    }
    v
}

/// The nominal run's fuel under the chosen dynamics less that in free space (kg).
fn extra_fuel(job: &Job) -> f64 {
    job.nominal.fuel_used_total - job.nominal_free_space.fuel_used_total
}

/// A number for the table: 4 significant digits, or a dash where there is none.
fn num(v: f64) -> String {
    if !v.is_finite() {
        return "-".into();
    }
    if v == 0.0 {
        return "0".into();
    }
    format!("{v:.4e}")
}

fn table_row(out: &mut String, label: &str, s: &Option<Stats>, nominal: f64) {
    let cells = match s {
        Some(s) => [s.mean, s.std, s.p5, s.p50, s.p95, s.p99, s.max].map(num),
        None => std::array::from_fn(|_| "-".to_string()),
    };
    let _ = write!(out, "{label:<34}");
    for c in cells.iter().chain(std::iter::once(&num(nominal))) {
        let _ = write!(out, " {c:>11}");
    }
    out.push('\n');
}

/// The human-readable summary.
pub fn job_text(job: &Job) -> String {
    let h = &job.header;
    let s = Summary::of(&job.records, h.spacecraft.len());
    let mut out = String::new();
    let dynamics = match h.dynamics.as_str() {
        "hill" => format!("hill (Clohessy-Wiltshire, n = {:e} rad/s)", h.mean_motion),
        d => d.to_string(),
    };
    let _ = writeln!(out, "Monte Carlo of {}", h.scene);
    let of = match job.shard {
        Some((k, n)) => {
            let r = crate::sim::montecarlo::shard_range(h.runs_requested, k, n);
            let whole = h.runs_requested;
            match r.is_empty() {
                true => format!("0 runs, shard {k}/{n}: none of the {whole}"),
                false => format!(
                    "{} runs, shard {k}/{n}: runs {} to {} of {whole}",
                    r.end - r.start,
                    r.start,
                    r.end - 1
                ),
            }
        }
        None => format!("{} runs", h.runs_requested),
    };
    let _ = writeln!(
        out,
        "{} of {of} (seed {}), dynamics: {dynamics}",
        s.runs, h.seed
    );
    let _ = write!(out, "{:<34}", "quantity");
    for c in ["mean", "std", "p5", "p50", "p95", "p99", "max", "nominal"] {
        let _ = write!(out, " {c:>11}");
    }
    out.push('\n');
    let nom = &job.nominal;
    table_row(
        &mut out,
        "fuel used, total (kg)",
        &s.fuel_used_total,
        nom.fuel_used_total,
    );
    let att = nom.final_attitude_error_deg;
    table_row(
        &mut out,
        "final attitude error (deg)",
        &s.final_attitude_error_deg,
        att,
    );
    for (i, name) in h.spacecraft.iter().enumerate() {
        table_row(
            &mut out,
            &format!("{name} fuel used (kg)"),
            &s.fuel_used[i],
            nom.fuel_used[i],
        );
        let (pe, te) = (&s.final_position_error[i], &s.max_tracking_error[i]);
        let label = format!("{name} final position error (m)");
        table_row(&mut out, &label, pe, nom.final_position_error[i]);
        let label = format!("{name} largest tracking error (m)");
        table_row(&mut out, &label, te, nom.max_tracking_error[i]);
    }
    dry_lines(&mut out, job, &s);
    out
}

fn dry_lines(out: &mut String, job: &Job, s: &Summary) {
    let h = &job.header;
    let (p, (lo, hi)) = s.p_any_dry();
    let _ = writeln!(
        out,
        "P(any tank dry) = {p:.4} (95 % Wilson interval {lo:.4} to {hi:.4}); dry runs: {}",
        h.spacecraft
            .iter()
            .zip(&s.dry_count)
            .map(|(n, c)| format!("{n} {c}"))
            .collect::<Vec<_>>()
            .join(", ")
    );
    let l = s.most_often_limiting();
    if s.runs > 0 {
        let _ = writeln!(
            out,
            "most often limiting (least fuel left): {} ({} of {} runs)",
            h.spacecraft[l], s.limiting_count[l], s.runs
        );
    }
    // In free space the nominal run is its own free-space run: the line would always say +0.
    if h.dynamics != "hill" {
        return;
    }
    let free = job.nominal_free_space.fuel_used_total;
    let extra = extra_fuel(job);
    let pct = if free > 0.0 {
        100.0 * extra / free
    } else {
        0.0
    };
    let _ = writeln!(
        out,
        "nominal fuel in {} dynamics against free space: {} kg ({pct:+.3} %)",
        h.dynamics,
        format_args!("{extra:+.4e}")
    );
}

fn csv_field(s: &str) -> String {
    if s.contains([',', '"', '\n', '\r']) {
        format!("\"{}\"", s.replace('"', "\"\""))
    } else {
        s.to_string()
    }
}

/// One row per run: the run index, the totals, then per spacecraft its initial fuel, fuel used,
/// final position error, largest tracking error and when its tank ran dry (empty: never).
pub fn write_runs_csv(job: &Job, out: &mut dyn Write) -> std::io::Result<()> {
    let mut header = String::from("run,fuel_used_total,final_attitude_error_deg");
    for n in &job.header.spacecraft {
        for f in [
            "fuel_initial",
            "fuel_used",
            "final_position_error",
            "max_tracking_error",
            "dry_at",
        ] {
            let _ = write!(header, ",{}", csv_field(&format!("{n}_{f}")));
        }
    }
    writeln!(out, "{header}")?;
    for r in &job.records {
        let mut row = format!(
            "{},{},{}",
            r.run, r.fuel_used_total, r.final_attitude_error_deg
        );
        for i in 0..r.fuel_used.len() {
            let dry = r.dry_at[i].map(|t| t.to_string()).unwrap_or_default();
            let _ = write!(
                row,
                ",{},{},{},{},{dry}",
                r.fuel_initial[i],
                r.fuel_used[i],
                r.final_position_error[i],
                r.max_tracking_error[i]
            );
        }
        writeln!(out, "{row}")?;
    }
    Ok(())
}

/// Why shards cannot be merged.
#[derive(Debug, thiserror::Error)]
pub enum MergeError {
    #[error("{file}: not the JSON of a `pivot montecarlo --shard K/N --json` run: {reason}")]
    NotAShard { file: String, reason: String },
    #[error(
        "{file}: {what} differs from {first}'s ({this} against {other}); shards merge only from one job"
    )]
    Mismatch {
        file: String,
        first: String,
        what: &'static str,
        this: String,
        other: String,
    },
    #[error("{file}: shard {index}/{count} is given twice")]
    Overlap {
        file: String,
        index: u64,
        count: u64,
    },
    #[error("shard {index}/{count} is missing (or incomplete: {have} of its {want} runs)")]
    Missing {
        index: u64,
        count: u64,
        have: usize,
        want: u64,
    },
}

/// One shard file's job, as merge reads it.
pub fn parse_shard(file: &str, text: &str) -> Result<Job, MergeError> {
    let bad = |reason: String| MergeError::NotAShard {
        file: file.to_string(),
        reason,
    };
    let v: Value = serde_json::from_str(text).map_err(|e| bad(e.to_string()))?;
    let take = |key: &str| {
        v.get(key)
            .cloned()
            .ok_or_else(|| bad(format!("no \"{key}\"")))
    };
    let header: JobHeader = serde_json::from_value(take("job")?).map_err(|e| bad(e.to_string()))?;
    let part: ShardPart = serde_json::from_value(take("shard")?).map_err(|e| bad(e.to_string()))?;
    let [nominal, nominal_free_space]: [RunRecord; 2] =
        serde_json::from_value(take("nominal_runs")?).map_err(|e| bad(e.to_string()))?;
    Ok(Job {
        header,
        records: part.records,
        nominal,
        nominal_free_space,
        shard: Some((part.index, part.count)),
        compare: Vec::new(),
    })
}

/// The shards of one job as that job run whole: refused if they come from different jobs, if a
/// shard is given twice, or if one is missing or incomplete.
pub fn merge(shards: Vec<(String, Job)>) -> Result<Job, MergeError> {
    let Some((first_file, first)) = shards.first().cloned() else {
        return Err(MergeError::Missing {
            index: 1,
            count: 1,
            have: 0,
            want: 0,
        });
    };
    let mut parts = Vec::new();
    for (file, job) in shards {
        check_same(&file, &first_file, &first, &job)?;
        parts.push((file, job.shard.unwrap_or((1, 1)), job.records));
    }
    let records = stitch(parts, first.header.runs_requested, |r| r.run)?;
    Ok(Job {
        records,
        shard: None,
        compare: Vec::new(),
        ..first
    })
}

/// `job` (from `file`) belongs to the same job as `first` (from `first_file`).
fn check_same(file: &str, first_file: &str, first: &Job, job: &Job) -> Result<(), MergeError> {
    let count = |j: &Job| j.shard.map_or(1, |s| s.1);
    let (a, b) = ((&first.header, count(first)), (&job.header, count(job)));
    check_header(file, first_file, a, b)?;
    if first.nominal != job.nominal || first.nominal_free_space != job.nominal_free_space {
        return Err(MergeError::Mismatch {
            file: file.to_string(),
            first: first_file.to_string(),
            what: "the job",
            this: job.header.fingerprint.clone(),
            other: first.header.fingerprint.clone(),
        });
    }
    Ok(())
}

/// The header and shard count `b` (from `file`) are those of `a` (from `first_file`).
fn check_header(
    file: &str,
    first_file: &str,
    (a, ca): (&JobHeader, u64),
    (b, cb): (&JobHeader, u64),
) -> Result<(), MergeError> {
    let differs = |what: &'static str, this: String, other: String| MergeError::Mismatch {
        file: file.to_string(),
        first: first_file.to_string(),
        what,
        this,
        other,
    };
    if a.fingerprint != b.fingerprint || a.scene != b.scene {
        return Err(differs(
            "the scene",
            b.fingerprint.clone(),
            a.fingerprint.clone(),
        ));
    }
    if a.seed != b.seed {
        return Err(differs("the seed", b.seed.to_string(), a.seed.to_string()));
    }
    if a.runs_requested != b.runs_requested {
        let (t, o) = (b.runs_requested.to_string(), a.runs_requested.to_string());
        return Err(differs("the number of runs", t, o));
    }
    if ca != cb {
        return Err(differs(
            "the number of shards",
            cb.to_string(),
            ca.to_string(),
        ));
    }
    if a != b {
        return Err(differs(
            "the job",
            b.fingerprint.clone(),
            a.fingerprint.clone(),
        ));
    }
    Ok(())
}

/// Per choice: its summary and the paired difference of its total fuel against the scene's.
fn compare_json(job: &Job) -> Value {
    let n = job.header.spacecraft.len();
    let rows = job.compare.iter().map(|e| {
        let s = Summary::of(&e.records, n);
        let (p, (lo, hi)) = s.p_any_dry();
        let d = paired_difference(&job.records, &e.records, |r| r.fuel_used_total);
        json!({
            "strategy": e.strategy,
            "rotation_point": e.rotation_point,
            "runs": s.runs,
            "fuel_used_total": stats_json(&s.fuel_used_total),
            "final_attitude_error_deg": stats_json(&s.final_attitude_error_deg),
            "fuel_used": per_spacecraft(&job.header.spacecraft, &s.fuel_used),
            "p_any_dry": p,
            "p_any_dry_ci95": [lo, hi],
            "fuel_used_total_minus_scene": d.map(|(m, (a, b))| json!({"mean": m, "ci95": [a, b]})),
        })
    });
    Value::Array(rows.collect())
}

/// The `--compare` table: one row per choice, paired against the scene's.
pub fn compare_text(job: &Job) -> String {
    let n = job.header.spacecraft.len();
    let mut out = String::from(
        "\nrotation-point choices over the same drawn errors (paired against the scene's):\n",
    );
    let _ = writeln!(
        out,
        "{:<10} {:>11} {:>11} {:>11} {:>9} {:>12}  95 % interval",
        "choice", "fuel mean", "fuel p95", "att. p95", "P(dry)", "fuel - scene"
    );
    for e in &job.compare {
        let s = Summary::of(&e.records, n);
        let pick = |st: &Option<Stats>, f: fn(&Stats) -> f64| st.as_ref().map_or(f64::NAN, f);
        let d = paired_difference(&job.records, &e.records, |r| r.fuel_used_total);
        let (dm, ci) = match d {
            Some((m, (a, b))) => (num(m), format!("{} to {}", num(a), num(b))),
            None => ("-".into(), "-".into()),
        };
        let _ = writeln!(
            out,
            "{:<10} {:>11} {:>11} {:>11} {:>9.4} {:>12}  {ci}",
            e.strategy,
            num(pick(&s.fuel_used_total, |s| s.mean)),
            num(pick(&s.fuel_used_total, |s| s.p95)),
            num(pick(&s.final_attitude_error_deg, |s| s.p95)),
            s.p_any_dry().0,
            dm,
        );
    }
    out
}

/// What a campaign job flew besides its header: the strategies in order, the planner's lifetime
/// of each, the reserve, and every strategy's closed-loop flight without errors.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct CampaignSetup {
    pub strategies: Vec<String>,
    pub nominal_lifetime: Vec<usize>,
    pub reserve: f64,
    pub nominal: CampaignRun,
}

/// A campaign job's outcome (`pivot montecarlo` of a scene with `[campaign]`).
#[derive(Clone, Debug, PartialEq)]
pub struct CampaignJob {
    pub header: JobHeader,
    pub setup: CampaignSetup,
    pub records: Vec<CampaignRun>,
    pub shard: Option<(u64, u64)>,
}

/// The part of a campaign shard that merge needs.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct CampaignShardPart {
    pub index: u64,
    pub count: u64,
    pub records: Vec<CampaignRun>,
}

/// The header of a campaign job: its fingerprint also covers the `[campaign]` table, so shards of
/// campaigns that differ only there do not merge.
pub fn campaign_header(scene: &Scene, seed: u64, runs: u64) -> JobHeader {
    let mut h = JobHeader::new(scene, seed, runs);
    let text = format!("{}|{:?}", h.fingerprint, scene.campaign);
    let mut f: u64 = 0xcbf2_9ce4_8422_2325;
    for b in text.bytes() {
        f ^= u64::from(b);
        f = f.wrapping_mul(0x0000_0100_0000_01b3);
    }
    h.fingerprint = format!("{f:016x}");
    h
}

impl CampaignJob {
    /// The summary of strategy `k`.
    pub fn summary(&self, k: usize) -> LifetimeSummary {
        let centroid = self.setup.strategies.iter().position(|s| s == "centroid");
        let nominal = self.setup.nominal_lifetime[k];
        let n = self.header.spacecraft.len();
        LifetimeSummary::of(&self.records, (k, nominal, centroid), n)
    }
}

/// Lifetime statistics with the minimum (retargets).
fn lifetime_json(s: &LifetimeSummary) -> Value {
    let mut v = stats_json(&s.lifetime);
    if let (Some(o), Some(min)) = (v.as_object_mut(), s.min) {
        o.insert("min".into(), json!(min));
    }
    v
}

/// The campaign summary as one JSON object; a shard's also carries its runs for merge.
pub fn campaign_json(job: &CampaignJob) -> Value {
    let (h, setup) = (&job.header, &job.setup);
    let rows = setup.strategies.iter().enumerate().map(|(k, name)| {
        let s = job.summary(k);
        let (p, (lo, hi)) = s.p_below_nominal();
        json!({
            "strategy": name,
            "runs": s.runs,
            "lifetime": lifetime_json(&s),
            "nominal_lifetime": setup.nominal_lifetime[k],
            "nominal_closed_loop_lifetime": setup.nominal.strategies[k].completed,
            "p_below_nominal": p,
            "p_below_nominal_ci95": [lo, hi],
            "censored": s.censored,
            "exhausted_by": h.spacecraft.iter().zip(&s.exhausted_by)
                .map(|(n, c)| json!({"spacecraft": n, "runs": c})).collect::<Vec<_>>(),
            "fuel_used_total": stats_json(&s.fuel_used_total),
            "lifetime_minus_centroid": s.minus_centroid
                .map(|(m, (a, b))| json!({"mean": m, "ci95": [a, b]})),
        })
    });
    let mut v = json!({
        "scene": h.scene,
        "runs": job.records.len(),
        "runs_requested": h.runs_requested,
        "seed": h.seed,
        "dynamics": h.dynamics,
        "mean_motion": h.mean_motion,
        "reserve": setup.reserve,
        "campaign": rows.collect::<Vec<_>>(),
        "job": h,
        "campaign_setup": setup,
    });
    if let (Some((index, count)), Some(o)) = (job.shard, v.as_object_mut()) {
        let part = CampaignShardPart {
            index,
            count,
            records: job.records.clone(),
        };
        o.insert("campaign_shard".into(), json!(part));
    }
    v
}

/// A lifetime for the table: whole retargets as integers, a mean or spread to 2 decimals.
fn life(v: f64) -> String {
    match v.fract() == 0.0 {
        true => format!("{v:.0}"),
        false => format!("{v:.2}"),
    }
}

/// The human-readable campaign summary: one row per strategy, then who ended the runs.
pub fn campaign_text(job: &CampaignJob) -> String {
    let (h, setup) = (&job.header, &job.setup);
    let mut out = format!("Monte Carlo of campaign {}\n", h.scene);
    let _ = writeln!(
        out,
        "{} of {} runs (seed {}), dynamics: {}, reserve {} kg; lifetimes in retargets, each run \
         flying every strategy's nominal retargets in closed loop",
        job.records.len(),
        h.runs_requested,
        h.seed,
        h.dynamics,
        setup.reserve
    );
    let _ = writeln!(
        out,
        "{:<10} {:>7} {:>7} {:>8} {:>7} {:>5} {:>5} {:>5} {:>5} {:>5} {:>5} {:>11} {:>8}  lifetime - centroid, 95 % interval",
        "strategy",
        "planned",
        "closed",
        "mean",
        "std",
        "p5",
        "p50",
        "p95",
        "p99",
        "min",
        "max",
        "P(<planned)",
        "censored",
    );
    for (k, name) in setup.strategies.iter().enumerate() {
        campaign_row(&mut out, job, k, name);
    }
    for (k, name) in setup.strategies.iter().enumerate() {
        let s = job.summary(k);
        let by: Vec<String> = h
            .spacecraft
            .iter()
            .zip(&s.exhausted_by)
            .map(|(n, c)| format!("{n} {c}"))
            .collect();
        let _ = writeln!(out, "{name}: runs ended by {}", by.join(", "));
    }
    out
}

fn campaign_row(out: &mut String, job: &CampaignJob, k: usize, name: &str) {
    let s = job.summary(k);
    let cells = match &s.lifetime {
        Some(l) => [
            l.mean,
            l.std,
            l.p5,
            l.p50,
            l.p95,
            l.p99,
            s.min.unwrap_or(l.p5),
            l.max,
        ]
        .map(life),
        None => std::array::from_fn(|_| "-".to_string()),
    };
    let d = match s.minus_centroid {
        Some((m, (a, b))) => format!("{m:+.2} ({a:+.2} to {b:+.2})"),
        None => "-".into(),
    };
    let _ = write!(
        out,
        "{name:<10} {:>7} {:>7}",
        job.setup.nominal_lifetime[k], job.setup.nominal.strategies[k].completed
    );
    for (c, w) in cells.iter().zip([8, 7, 5, 5, 5, 5, 5, 5]) {
        let _ = write!(out, " {c:>w$}");
    }
    let _ = writeln!(
        out,
        " {:>11.4} {:>8}  {d}",
        s.p_below_nominal().0,
        s.censored
    );
}

/// One row per (run, strategy): the retargets completed, whether the nominal list ran out first
/// (censored), the spacecraft that ended it, and the fuel used in all and per spacecraft.
pub fn write_campaign_csv(job: &CampaignJob, out: &mut dyn Write) -> std::io::Result<()> {
    let names = &job.header.spacecraft;
    let mut header =
        String::from("run,strategy,retargets_completed,censored,exhausted_by,fuel_used_total");
    for n in names {
        let _ = write!(header, ",{}", csv_field(&format!("{n}_fuel_used")));
    }
    writeln!(out, "{header}")?;
    for r in &job.records {
        for (k, l) in r.strategies.iter().enumerate() {
            let by = l
                .exhausted_by
                .map(|i| csv_field(&names[i]))
                .unwrap_or_default();
            let mut row = format!(
                "{},{},{},{},{by},{}",
                r.run,
                job.setup.strategies[k],
                l.completed,
                l.censored(),
                l.fuel_used_total()
            );
            for u in &l.fuel_used {
                let _ = write!(row, ",{u}");
            }
            writeln!(out, "{row}")?;
        }
    }
    Ok(())
}

/// A shard file's job, plain or campaign, as merge reads it.
pub enum AnyShard {
    Plain(Box<Job>),
    Campaign(Box<CampaignJob>),
}

/// Reads one shard file: a campaign shard carries `campaign_shard`, a plain one `shard`.
pub fn parse_any_shard(file: &str, text: &str) -> Result<AnyShard, MergeError> {
    let bad = |reason: String| MergeError::NotAShard {
        file: file.to_string(),
        reason,
    };
    let v: Value = serde_json::from_str(text).map_err(|e| bad(e.to_string()))?;
    if v.get("campaign_shard").is_none() {
        return parse_shard(file, text).map(|j| AnyShard::Plain(Box::new(j)));
    }
    let take = |key: &str| {
        v.get(key)
            .cloned()
            .ok_or_else(|| bad(format!("no \"{key}\"")))
    };
    let header: JobHeader = serde_json::from_value(take("job")?).map_err(|e| bad(e.to_string()))?;
    let setup: CampaignSetup =
        serde_json::from_value(take("campaign_setup")?).map_err(|e| bad(e.to_string()))?;
    let part: CampaignShardPart =
        serde_json::from_value(take("campaign_shard")?).map_err(|e| bad(e.to_string()))?;
    Ok(AnyShard::Campaign(Box::new(CampaignJob {
        header,
        setup,
        records: part.records,
        shard: Some((part.index, part.count)),
    })))
}

/// The shards of one campaign job as that job run whole (refused as `merge` refuses).
pub fn merge_campaign(shards: Vec<(String, CampaignJob)>) -> Result<CampaignJob, MergeError> {
    let Some((first_file, first)) = shards.first().cloned() else {
        return Err(MergeError::Missing {
            index: 1,
            count: 1,
            have: 0,
            want: 0,
        });
    };
    let count = |j: &CampaignJob| j.shard.map_or(1, |s| s.1);
    let mut parts = Vec::new();
    for (file, job) in shards {
        let (a, b) = ((&first.header, count(&first)), (&job.header, count(&job)));
        check_header(&file, &first_file, a, b)?;
        if job.setup != first.setup {
            let what = "the campaign's nominal flight";
            let (t, o) = (
                job.header.fingerprint.clone(),
                first.header.fingerprint.clone(),
            );
            return Err(MergeError::Mismatch {
                file,
                first: first_file,
                what,
                this: t,
                other: o,
            });
        }
        parts.push((file, job.shard.unwrap_or((1, 1)), job.records));
    }
    let records = stitch(parts, first.header.runs_requested, |r| r.run)?;
    Ok(CampaignJob {
        records,
        shard: None,
        ..first
    })
}

/// The runs of shards `(file, (index, count), runs)` in run order: refused where a shard is out
/// of range or given twice, or one is missing or incomplete.
fn stitch<T>(
    parts: Vec<(String, (u64, u64), Vec<T>)>,
    runs: u64,
    run_of: fn(&T) -> u64,
) -> Result<Vec<T>, MergeError> {
    let count = parts.first().map_or(1, |p| p.1.1);
    let mut by_index: Vec<Option<Vec<T>>> = (0..count).map(|_| None).collect();
    for (file, (index, c), records) in parts {
        if index == 0 || index > c {
            return Err(MergeError::NotAShard {
                file,
                reason: format!("shard {index}/{c} is not one of 1/{c} to {c}/{c}"),
            });
        }
        let slot = &mut by_index[index as usize - 1];
        if slot.is_some() {
            return Err(MergeError::Overlap { file, index, count });
        }
        *slot = Some(records);
    }
    let mut out = Vec::with_capacity(runs as usize);
    for (k, have) in by_index.into_iter().enumerate() {
        let index = k as u64 + 1;
        let want = crate::sim::montecarlo::shard_range(runs, index, count);
        let have = have.unwrap_or_default();
        let complete = have.len() as u64 == want.end - want.start
            && have.iter().zip(want.clone()).all(|(r, i)| run_of(r) == i);
        if !complete {
            return Err(MergeError::Missing {
                index,
                count,
                have: have.len(),
                want: want.end - want.start,
            });
        }
        out.extend(have);
    }
    Ok(out)
}
