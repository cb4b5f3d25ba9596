#!/usr/bin/env bash
# The Slurm recipe of docs/montecarlo.md ("Slurm: a job array"), run as written on a one-node
# cluster started here on localhost: munged, slurmctld and slurmd as root, a minimal slurm.conf
# with the node's CPUs and memory as `slurmd -C` reads them, state and logs under target/. The
# array flies 4 shards, the merge job waits for them (--dependency=afterok), and its mc.json
# must be the bytes of one `pivot montecarlo` run of the same job. Skips with a notice where
# Slurm, munge, root or the built pivot is missing. Run by .ci/run after the Python tests.
set -euo pipefail
root="$(cd "$(dirname "$0")/../.." && pwd)"
pivot="${PIVOT_CLI:-$root/target/release/pivot}"
runs=400

skip() {
    echo "slurm test skipped: $*"
    exit 0
}

for tool in sbatch squeue sinfo slurmctld slurmd munged; do
    command -v "$tool" >/dev/null || skip "$tool not found (Debian: apt-get install slurm-wlm munge)"
done
[ "$(id -u)" -eq 0 ] || skip "the daemons are started as root, and this is uid $(id -u)"
[ -x "$pivot" ] || skip "$pivot is not built (cargo build --release)"
[ -r /etc/munge/munge.key ] || skip "/etc/munge/munge.key is missing (the munge package makes it)"

work="$root/target/slurm"
rm -rf "$work"
mkdir -p "$work/state" "$work/spool" "$work/job/bin"
chmod 755 "$work"
export SLURM_CONF="$work/slurm.conf"

# The daemons started here, stopped by their own pids whatever happens.
stop_daemons() {
    for f in slurmd slurmctld munged; do
        [ -f "$work/$f.pid" ] && kill "$(cat "$work/$f.pid")" 2>/dev/null || true
    done
}
trap stop_daemons EXIT

fail() {
    echo "slurm test FAILED: $*" >&2
    for log in munged slurmctld slurmd; do
        echo "--- $log.log" >&2
        tail -n 30 "$work/$log.log" >&2 2>/dev/null || true
    done
    exit 1
}

write_conf() {
    local node host
    node="$(slurmd -C | head -n 1)"
    host="$(hostname -s)"
    cat > "$SLURM_CONF" <<CONF
ClusterName=pivot-ci
SlurmctldHost=$host(127.0.0.1)
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
AuthInfo=socket=$work/munge.socket
CredType=cred/munge
StateSaveLocation=$work/state
SlurmdSpoolDir=$work/spool
SlurmctldPidFile=$work/slurmctld.pid
SlurmdPidFile=$work/slurmd.pid
SlurmctldLogFile=$work/slurmctld.log
SlurmdLogFile=$work/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
SchedulerType=sched/backfill
# Scheduled at once after each job ends (the default waits up to 3 s): the array runs sooner.
SchedulerParameters=batch_sched_delay=0,sched_min_interval=0
ReturnToService=2
MpiDefault=none
$node NodeAddr=127.0.0.1 State=UNKNOWN
PartitionName=main Nodes=ALL Default=YES MaxTime=INFINITE State=UP
CONF
}

start_daemons() {
    munged --force --socket="$work/munge.socket" --pid-file="$work/munged.pid" \
        --log-file="$work/munged.log" --seed-file="$work/munged.seed" ||
        fail "munged did not start"
    slurmctld -i || fail "slurmctld did not start"
    slurmd || fail "slurmd did not start"
    for _ in $(seq 60); do
        sinfo -h -o %t 2>/dev/null | grep -q -x idle && return 0
        sleep 1
    done
    fail "the node is not idle after 60 s: $(sinfo -h -o '%n %t %E' 2>&1)"
}

# The fenced ```bash blocks of docs/montecarlo.md's Slurm section: the array script, then the
# submitting commands.
doc_block() {
    awk -v want="$1" '
        /^```/ { fence = !fence }
        !fence && /^#+ / { on = ($0 == "### Slurm: a job array") ; next }
        on && /^```bash$/ { n++; inside = (n == want); next }
        on && /^```$/ { inside = 0; next }
        inside { print }
    ' "$root/docs/montecarlo.md"
}

run_recipe() {
    doc_block 1 > "$work/job/mc-shards.sh"
    doc_block 2 > "$work/job/submit.sh"
    grep -q -- '--array=1-4' "$work/job/mc-shards.sh" || fail "no array script in docs/montecarlo.md"
    grep -q -- 'afterok' "$work/job/submit.sh" || fail "no merge job in docs/montecarlo.md"
    ln -s "$root/scenes" "$work/job/scenes"
    ln -s "$pivot" "$work/job/bin/pivot"
    (cd "$work/job" && PATH="$work/job/bin:$PATH" RUNS="$runs" bash submit.sh) ||
        fail "the doc's sbatch commands failed"
    for _ in $(seq 300); do
        [ -z "$(squeue -h 2>/dev/null)" ] && return 0
        sleep 1
    done
    fail "jobs still queued after 300 s: $(squeue 2>&1)"
}

check_result() {
    local shards
    shards="$(ls "$work"/job/mc-shard-*.json 2>/dev/null | wc -l)"
    [ "$shards" -eq 4 ] || fail "$shards shard files, not 4: $(cat "$work"/job/slurm-*.out 2>/dev/null)"
    [ -s "$work/job/mc.json" ] || fail "the merge job wrote no mc.json: $(cat "$work"/job/slurm-*.out 2>/dev/null)"
    (cd "$root" && "$pivot" montecarlo scenes/montecarlo-table1.toml --runs "$runs" --seed 1 \
        --json) > "$work/one-run.json"
    cmp -s "$work/job/mc.json" "$work/one-run.json" ||
        fail "the merged mc.json differs from one run of the job"
}

# "A job whose shards partly failed": the merge names the missing shards, an array of those
# alone flies them again, and the merge is then the same.
resume() {
    local said
    rm "$work/job/mc-shard-2.json" "$work/job/mc-shard-3.json" "$work/job/mc.json"
    said="$(cd "$work/job" && "$pivot" montecarlo merge mc-shard-*.json --json 2>&1 >/dev/null)" &&
        fail "the merge of 2 shards of 4 succeeded"
    [ "$said" = "error: 2 of the 4 shards are missing or incomplete: 2/4 to 3/4; fly those and merge again" ] ||
        fail "the merge of 2 shards of 4 said: $said"
    (cd "$work/job" && PATH="$work/job/bin:$PATH" RUNS="$runs" sbatch --wait --array=2-3 mc-shards.sh) ||
        fail "the resubmitted array failed"
    (cd "$work/job" && "$pivot" montecarlo merge mc-shard-*.json --json > mc.json) ||
        fail "the merge after the resume failed"
    cmp -s "$work/job/mc.json" "$work/one-run.json" || fail "the resumed job differs from one run"
}

# "Slurm through Dask": the dask-jobqueue recipe, where PIVOT_PYTHON (a Python with pivot and
# dask-jobqueue) is given.
jobqueue() {
    local rc=0
    if [ -z "${PIVOT_PYTHON:-}" ]; then
        echo "dask-jobqueue recipe skipped: PIVOT_PYTHON (a Python with pivot, dask-jobqueue) not set"
        return 0
    fi
    "$PIVOT_PYTHON" "$root/tests/slurm/jobqueue_recipe.py" "$work" || rc=$?
    [ "$rc" -eq 0 ] || [ "$rc" -eq 77 ] || fail "the dask-jobqueue recipe (exit status $rc)"
}

start=$SECONDS
write_conf
start_daemons
run_recipe
check_result
resume
jobqueue
echo "slurm: the docs' job array (4 shards of $runs runs), its merge and a resume of 2 shards equal one run ($((SECONDS - start)) s)"
