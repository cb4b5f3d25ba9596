//! `pivot montecarlo merge`: the shards of one job read back and stitched into that job, refused
//! where they do not make one job.

use serde_json::Value;

use super::montecarlo::job::{
    CampaignMonteCarlo, CampaignSetup, CampaignShardPart, JobHeader, MonteCarloOutcome,
    MonteCarloResult, ShardPart,
};
use crate::sim::montecarlo::RunRecord;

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
pub fn parse_shard(file: &str, text: &str) -> Result<MonteCarloResult, MergeError> {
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
    // Two nominal runs, and a third with on/off thrusters: the same flown throttled.
    let nominal_runs: Vec<RunRecord> =
        serde_json::from_value(take("nominal_runs")?).map_err(|e| bad(e.to_string()))?;
    let mut runs = nominal_runs.into_iter();
    let (Some(nominal), Some(nominal_free_space), nominal_throttled, None) =
        (runs.next(), runs.next(), runs.next(), runs.next())
    else {
        return Err(bad(
            "\"nominal_runs\" holds neither two runs nor three".into()
        ));
    };
    let free_space_plan = match v.get("free_space_plan_run") {
        Some(run) => Some(serde_json::from_value(run.clone()).map_err(|e| bad(e.to_string()))?),
        None => None,
    };
    Ok(MonteCarloResult {
        header,
        records: part.records,
        nominal,
        nominal_free_space,
        free_space_plan,
        nominal_throttled,
        shard: Some((part.index, part.count)),
        compare: Vec::new(),
    })
}

/// The shards of one job as that job run whole: refused if they come from different jobs, if a
/// shard is given twice, or if one is missing or incomplete.
pub fn merge(shards: Vec<(String, MonteCarloResult)>) -> Result<MonteCarloResult, MergeError> {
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
    Ok(MonteCarloResult {
        records,
        shard: None,
        compare: Vec::new(),
        ..first
    })
}

/// `job` (from `file`) belongs to the same job as `first` (from `first_file`).
fn check_same(
    file: &str,
    first_file: &str,
    first: &MonteCarloResult,
    job: &MonteCarloResult,
) -> Result<(), MergeError> {
    let count = |j: &MonteCarloResult| j.shard.map_or(1, |s| s.1);
    let (a, b) = ((&first.header, count(first)), (&job.header, count(job)));
    check_header(file, first_file, a, b)?;
    if first.nominal != job.nominal
        || first.nominal_free_space != job.nominal_free_space
        || first.free_space_plan != job.free_space_plan
        || first.nominal_throttled != job.nominal_throttled
    {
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

/// Reads one shard file: a campaign shard carries `campaign_shard`, a plain one `shard`.
pub fn parse_any_shard(file: &str, text: &str) -> Result<MonteCarloOutcome, MergeError> {
    let bad = |reason: String| MergeError::NotAShard {
        file: file.to_string(),
        reason,
    };
    let v: Value = serde_json::from_str(text).map_err(|e| bad(e.to_string()))?;
    if v.get("campaign_shard").is_none() {
        return parse_shard(file, text).map(|j| MonteCarloOutcome::Plain(Box::new(j)));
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
    Ok(MonteCarloOutcome::Campaign(Box::new(CampaignMonteCarlo {
        header,
        setup,
        records: part.records,
        shard: Some((part.index, part.count)),
    })))
}

/// The shards of one campaign job as that job run whole (refused as `merge` refuses).
pub fn merge_campaign(
    shards: Vec<(String, CampaignMonteCarlo)>,
) -> Result<CampaignMonteCarlo, MergeError> {
    let Some((first_file, first)) = shards.first().cloned() else {
        return Err(MergeError::Missing {
            index: 1,
            count: 1,
            have: 0,
            want: 0,
        });
    };
    let count = |j: &CampaignMonteCarlo| j.shard.map_or(1, |s| s.1);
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
    Ok(CampaignMonteCarlo {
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
