"""Measures a Monte Carlo job through pivot.distributed on a two-worker Dask LocalCluster against
`pivot montecarlo` on the same cores, flown before and after it (docs/performance.md, "Monte Carlo
on Dask"), and the merge of 1000 parts of 100 runs from Python and from the command line.

    python python/bench/dask_vs_cli.py [RUNS]      (100000 unless given; target/release/pivot built)

Prints one line per measurement; checks that every result is the single-process one."""

import json
import os
import pickle
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import dask.distributed

import pivot
import pivot.distributed

ROOT = Path(__file__).resolve().parents[2]
SCENE = ROOT / "scenes" / "montecarlo-table1.toml"
CLI = ROOT / "target" / "release" / "pivot"
SEED = 1


class Recording:
    """An executor that keeps the futures it hands out, so their parts can be fetched again."""

    def __init__(self, client):
        self.client, self.futures = client, []

    def submit(self, fn, *args):
        self.futures.append(self.client.submit(fn, *args))
        return self.futures[-1]


def plain(x):
    """`x` with its arrays as lists and without the scene's path (the CLI prints it as given)."""
    if isinstance(x, dict):
        return {k: plain(v) for k, v in x.items() if k != "scene"}
    return x.tolist() if hasattr(x, "tolist") else x


def clock(f):
    start = time.perf_counter()
    value = f()
    return value, time.perf_counter() - start


def cli_job(runs):
    args = [CLI, "montecarlo", SCENE, "--runs", str(runs), "--seed", str(SEED), "--json"]
    out, wall = clock(lambda: subprocess.run(args, capture_output=True, text=True, check=True))
    print(f"pivot montecarlo: {runs} runs in {wall:.1f} s wall: {runs / wall:.0f} runs/s")
    return json.loads(out.stdout), wall


def dask_job(client, scene, runs, shards):
    rec = Recording(client)
    result, wall = clock(lambda: pivot.distributed.montecarlo(
        scene, executor=rec, shards=shards, runs=runs, seed=SEED))
    parts, fetch = clock(lambda: client.gather(rec.futures))
    merged, merge = clock(lambda: pivot.merge_montecarlo(parts))
    pickled, dumps = clock(lambda: [pickle.dumps(p) for p in parts])
    size = sum(len(p) for p in pickled)
    print(f"pivot.distributed on Dask, {shards} shards: {runs} runs in {wall:.1f} s wall: "
          f"{runs / wall:.0f} runs/s; of it the merge {merge:.2f} s; fetching the parts again "
          f"{fetch:.2f} s; pickling them {dumps:.2f} s ({size / 1e6:.1f} MB)")
    assert plain(merged) == plain(result)
    return result, wall, parts


def merge_1000(parts):
    merged, py = clock(lambda: pivot.merge_montecarlo(parts))
    with tempfile.TemporaryDirectory() as d:
        files = []
        for k, p in enumerate(parts):
            files.append(Path(d) / f"mc-shard-{k + 1}.json")
            files[-1].write_text(json.dumps(p))
        size = sum(f.stat().st_size for f in files)
        out, cli = clock(lambda: subprocess.run(
            [CLI, "montecarlo", "merge", *files, "--json"], capture_output=True, text=True,
            check=True))
    print(f"merge of {len(parts)} parts: pivot.merge_montecarlo {py:.2f} s; "
          f"pivot montecarlo merge of the files ({size / 1e6:.0f} MB) {cli:.2f} s")
    return merged, json.loads(out.stdout)


def main():
    runs = int(sys.argv[1]) if len(sys.argv) > 1 else 100_000
    scene = pivot.load_scene(SCENE)
    one, cli_before = cli_job(runs)
    with dask.distributed.LocalCluster(n_workers=2, processes=True, threads_per_worker=1,
                                       dashboard_address=None) as cluster, \
            dask.distributed.Client(cluster) as client:
        client.run(lambda: __import__("pivot").load_scene(str(SCENE)) and None)
        result, wall, _ = dask_job(client, scene, runs, 32)
        # The command line again, as the machine's speed drifts over minutes: their mean.
        _, cli_after = cli_job(runs)
        cli_wall = 0.5 * (cli_before + cli_after)
        print(f"Dask / CLI: {cli_wall / wall:.1%} of the command line's runs/s "
              f"(load average {os.getloadavg()[0]:.1f})")
        many, _, parts = dask_job(client, scene, runs, 1000)
    merged, from_files = merge_1000(parts)
    for got in (result, many, merged):
        assert {k: v for k, v in plain(got).items() if k != "records"} == plain(one)
    assert plain(from_files) == plain(one)
    print("every result is the single-process job's")


if __name__ == "__main__":  # Dask's worker processes import this file again
    main()
