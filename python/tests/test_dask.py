"""pivot.distributed on a real Dask cluster (a LocalCluster of two worker processes): the merged
job equals the single-process one bit for bit, also when a worker's process is killed while it
flies a shard. Skipped with a notice where dask.distributed is not installed."""

import os
import signal
import threading
import time

import pytest

import pivot
import pivot.distributed
from mcparts import TABLE1, assert_recipe_gives_the_job, bits

distributed = pytest.importorskip(
    "distributed", reason="dask.distributed is not installed (pip install dask distributed)")


@pytest.fixture(scope="module")
def client():
    cluster = distributed.LocalCluster(n_workers=2, processes=True, threads_per_worker=1,
                                       dashboard_address=None)
    with cluster, distributed.Client(cluster) as c:
        yield c


@pytest.fixture(scope="module")
def table1():
    return pivot.load_scene(TABLE1)


def test_a_job_on_two_dask_workers_is_the_single_process_job(client, table1):
    got = pivot.distributed.montecarlo(table1, executor=client, shards=5, runs=90, seed=4)
    assert bits(got) == bits(table1.montecarlo(runs=90, seed=4))


def shard_running(client, timeout=60):
    """(the address of a worker flying a shard, the shard's task), once one is."""
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        for address, keys in client.processing().items():
            for key in keys:
                if "_run_shard" in str(key):
                    return address, key
        time.sleep(0.02)
    raise AssertionError(f"no shard started in {timeout} s")


def test_a_worker_killed_in_the_middle_of_a_shard_costs_only_that_shard_flown_again(
        client, table1):
    # Four shards of 400 runs, a second or two each on a worker: the kill lands inside one.
    runs, seed = 1600, 11
    expected = table1.montecarlo(runs=runs, seed=seed)
    pids = client.run(os.getpid)
    result = []
    job = threading.Thread(target=lambda: result.append(pivot.distributed.montecarlo(
        table1, executor=client, shards=4, runs=runs, seed=seed)))
    job.start()
    victim, key = shard_running(client)
    time.sleep(0.3)
    assert key in client.processing()[victim], "the shard was done before the kill"
    os.kill(pids[victim], signal.SIGKILL)
    job.join(timeout=300)
    assert result, "the job did not finish after the worker was killed"
    # The killed process is gone (its nanny started another); the scheduler sent the shard out
    # twice and took one result; nothing was lost or counted twice (the merge takes each shard
    # once and refuses gaps), so the job is the single-process one.
    client.wait_for_workers(2, timeout=60)
    assert pids[victim] not in client.run(os.getpid).values()
    story = [row for row in client.story(key) if row[0] == "scheduler"]
    assert [row[3] for row in story].count("processing") == 2
    assert [row[3] for row in story].count("memory") == 1
    assert bits(result[0]) == bits(expected)


def test_the_docs_dask_recipe_gives_the_whole_job(tmp_path):
    assert_recipe_gives_the_job("### Dask", 60, tmp_path)
