//! `pivot montecarlo merge`: the shards of one job read back and stitched into that job, refused
//! where they do not make one job.

use serde_json::Value;

use super::montecarlo::job::{
    CampaignMonteCarlo, CampaignSetup, CampaignShardPart, JobHeader, MonteCarloOutcome,
    MonteCarloResult, ShardPart,
};
use crate::limits::{MC_RUNS, MC_SHARDS};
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
    /// More than one shard missing or incomplete: each as (index, runs it has, runs it needs).
    #[error(
        "{} of the {count} shards are missing or incomplete: {}; fly those and merge again",
        shards.len(),
        missing_list(*count, shards)
    )]
    SeveralMissing {
        count: u64,
        shards: Vec<(u64, usize, u64)>,
    },
}

/// `2/8, 4/8 to 6/8, 7/8 (3 of its 125 runs)`: runs of absent shards as ranges, an incomplete
/// one on its own with what it holds.
fn missing_list(count: u64, shards: &[(u64, usize, u64)]) -> String {
    let mut items: Vec<String> = Vec::new();
    let mut k = 0;
    while k < shards.len() {
        let (first, have, want) = shards[k];
        if have > 0 {
            items.push(format!("{first}/{count} ({have} of its {want} runs)"));
            k += 1;
            continue;
        }
        let mut last = k;
        while last + 1 < shards.len()
            && shards[last + 1].1 == 0
            && shards[last + 1].0 == shards[last].0 + 1
        {
            last += 1;
        }
        items.push(match last > k {
            true => format!("{first}/{count} to {}/{count}", shards[last].0),
            false => format!("{first}/{count}"),
        });
        k = last + 1;
    }
    items.join(", ")
}

/// One shard file's job, as merge reads it.
pub fn parse_shard(file: &str, text: &str) -> Result<MonteCarloResult, MergeError> {
    let v: Value = serde_json::from_str(text).map_err(|e| not_a_shard(file, e))?;
    plain_shard(file, &v)
}

fn not_a_shard(file: &str, reason: impl ToString) -> MergeError {
    MergeError::NotAShard {
        file: file.to_string(),
        reason: reason.to_string(),
    }
}

/// The value of `key` in a shard's JSON `v`, read as a `T`.
fn field<T: serde::de::DeserializeOwned>(
    file: &str,
    v: &Value,
    key: &str,
) -> Result<T, MergeError> {
    let value = v
        .get(key)
        .ok_or_else(|| not_a_shard(file, format!("no \"{key}\"")))?;
    T::deserialize(value).map_err(|e| not_a_shard(file, e))
}

/// A plain job's shard from its parsed JSON.
fn plain_shard(file: &str, v: &Value) -> Result<MonteCarloResult, MergeError> {
    let header: JobHeader = field(file, v, "job")?;
    let part: ShardPart = field(file, v, "shard")?;
    // Two nominal runs, and a third with on/off thrusters: the same flown throttled.
    let nominal_runs: Vec<RunRecord> = field(file, v, "nominal_runs")?;
    let mut runs = nominal_runs.into_iter();
    let (Some(nominal), Some(nominal_free_space), nominal_throttled, None) =
        (runs.next(), runs.next(), runs.next(), runs.next())
    else {
        return Err(not_a_shard(
            file,
            "\"nominal_runs\" holds neither two runs nor three",
        ));
    };
    let free_space_plan = match v.get("free_space_plan_run") {
        Some(_) => Some(field(file, v, "free_space_plan_run")?),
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
    let v: Value = serde_json::from_str(text).map_err(|e| not_a_shard(file, e))?;
    shard_of_json(file, &v)
}

/// One shard from its parsed JSON (a file read back, or the same values built elsewhere).
pub fn shard_of_json(file: &str, v: &Value) -> Result<MonteCarloOutcome, MergeError> {
    if v.get("campaign_shard").is_none() {
        return plain_shard(file, v).map(|j| MonteCarloOutcome::Plain(Box::new(j)));
    }
    let header: JobHeader = field(file, v, "job")?;
    let setup: CampaignSetup = field(file, v, "campaign_setup")?;
    let part: CampaignShardPart = field(file, v, "campaign_shard")?;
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
    if let Some((file, _, _)) = parts.first()
        && !(MC_SHARDS.contains(count) && MC_RUNS.contains(runs))
    {
        let why = format!("{count} shards of {runs} runs: beyond what pivot flies");
        return Err(not_a_shard(file, why));
    }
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
    let mut missing = Vec::new();
    for (k, have) in by_index.into_iter().enumerate() {
        let index = k as u64 + 1;
        let want = crate::sim::montecarlo::shard_range(runs, index, count);
        let have = have.unwrap_or_default();
        let complete = have.len() as u64 == want.end - want.start
            && have.iter().zip(want.clone()).all(|(r, i)| run_of(r) == i);
        match complete {
            true => out.extend(have),
            false => missing.push((index, have.len(), want.end - want.start)),
        }
    }
    match missing[..] {
        [] => {}
        [(index, have, want)] => {
            return Err(MergeError::Missing {
                index,
                count,
                have,
                want,
            });
        }
        _ => {
            return Err(MergeError::SeveralMissing {
                count,
                shards: missing,
            });
        }
    }
    Ok(out)
}
