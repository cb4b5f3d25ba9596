"""Monte Carlo jobs in shards: Scene.montecarlo(shard=...), pivot.merge_montecarlo and
pivot.distributed against the command line's --shard and merge, bit for bit."""

import concurrent.futures
import json
import multiprocessing
import pickle
import types

import pytest

import pivot
import pivot.distributed
from conftest import ROOT
from mcparts import CAMPAIGN, TABLE1, assert_recipe_gives_the_job, bits

RUNS, SEED = 70, 3


@pytest.fixture(scope="module")
def table1():
    return pivot.load_scene(TABLE1)


@pytest.fixture(scope="module")
def whole(table1):
    return table1.montecarlo(runs=RUNS, seed=SEED)


def cli_shards(cli, tmp_path, scene, runs, seed, n):
    """The shard files of `pivot montecarlo --shard K/N --json`, K = 1..n."""
    files = []
    for k in range(1, n + 1):
        out = cli("montecarlo", scene, "--runs", runs, "--seed", seed, "--shard", f"{k}/{n}",
                  "--json")
        files.append(tmp_path / f"shard-{k}-of-{n}.json")
        files[-1].write_text(out.stdout)
    return files


@pytest.mark.parametrize("n", [1, 3, 7])
def test_cli_and_python_shards_are_the_same_parts_and_merge_on_either_side(
        cli, tmp_path, table1, whole, n):
    files = cli_shards(cli, tmp_path, TABLE1, RUNS, SEED, n)
    parts = [table1.montecarlo(runs=RUNS, seed=SEED, shard=(k, n)) for k in range(1, n + 1)]
    cli_parts = [json.loads(f.read_text()) for f in files]
    # A Python part is the shard's JSON as plain values.
    assert [bits(p) for p in parts] == [bits(p) for p in cli_parts]
    # Python merges its own parts, the CLI's, and a mix of both, in any order: the whole job.
    mixed = [cli_parts[k] if k % 2 else parts[k] for k in range(n)][::-1]
    for given in (parts, cli_parts, mixed):
        assert bits(pivot.merge_montecarlo(given)) == bits(whole)
    # The CLI merges Python's parts (written by json.dump) into the bytes of one run.
    py_files = []
    for k, p in enumerate(parts):
        py_files.append(tmp_path / f"py-{k}.json")
        py_files[-1].write_text(json.dumps(p))
    one_run = cli("montecarlo", TABLE1, "--runs", RUNS, "--seed", SEED, "--json").stdout
    assert cli("montecarlo", "merge", *py_files[::-1], "--json").stdout == one_run


def test_a_campaign_job_shards_and_merges_the_same_way(cli, tmp_path):
    scene = pivot.load_scene(CAMPAIGN)
    whole = scene.montecarlo(runs=5, seed=2)
    parts = [scene.montecarlo(runs=5, seed=2, shard=(k, 3)) for k in (1, 2, 3)]
    assert "campaign_shard" in parts[0] and "records" not in whole
    assert bits(pivot.merge_montecarlo(parts[::-1])) == bits(whole)
    files = cli_shards(cli, tmp_path, CAMPAIGN, 5, 2, 3)
    assert bits(pivot.merge_montecarlo([json.loads(files[0].read_text()), parts[1], parts[2]])) \
        == bits(whole)
    # A plain job's part never merges into a campaign's.
    with pytest.raises(pivot.SceneError, match=r"^parts\[1\]: mixes campaign and plain shards"):
        pivot.merge_montecarlo([parts[0], pivot.load_scene(TABLE1).montecarlo(runs=5, shard=(2, 3))])


def test_parts_are_plain_data_that_pickle_and_json_carry(table1, whole):
    parts = [table1.montecarlo(runs=RUNS, seed=SEED, shard=(k, 2)) for k in (1, 2)]

    def plain(x):
        if isinstance(x, dict):
            return all(isinstance(k, str) and plain(v) for k, v in x.items())
        if isinstance(x, list):
            return all(plain(v) for v in x)
        return x is None or isinstance(x, (bool, int, float, str))

    assert all(plain(p) for p in parts)
    carried = [pickle.loads(pickle.dumps(p)) for p in parts]
    assert bits(pivot.merge_montecarlo(carried)) == bits(whole)
    assert bits(pivot.merge_montecarlo([json.loads(json.dumps(p)) for p in parts])) == bits(whole)


def test_a_scene_pickles_as_its_text_and_edits():
    scene = pivot.load_scene(TABLE1).with_mu(7.0).with_rotation_point([1.0, 2.0, 0.0])
    again = pickle.loads(pickle.dumps(scene))
    assert (again.file, again.name) == (scene.file, scene.name)
    assert again.plan() == scene.plan()
    assert bits(again.montecarlo(runs=9)) == bits(scene.montecarlo(runs=9))


@pytest.mark.parametrize("shard, says", [
    ((0, 3), "shard=(0, 3): K (this shard) allowed: 1 to N (3)"),
    ((4, 3), "shard=(4, 3): K (this shard) allowed: 1 to N (3)"),
    ((1, 0), "shard=(1, 0): N (the number of shards) allowed: 1 to 1000000"),
    ("1/3", "shard='1/3': allowed: a tuple (K, N) of whole numbers, 1 <= K <= N"),
    ([1, 3], "shard=[1, 3]: allowed: a tuple (K, N)"),
    ((1, 2, 3), "shard=(1, 2, 3): allowed: a tuple (K, N)"),
    ((-1, 3), "shard=(-1, 3): allowed: a tuple (K, N)"),
    ((1.0, 3), "shard=(1.0, 3): allowed: a tuple (K, N)"),
])
def test_a_bad_shard_is_one_line_naming_shard_and_what_is_allowed(table1, shard, says):
    with pytest.raises(pivot.SceneError) as e:
        table1.montecarlo(runs=10, shard=shard)
    assert str(e.value).startswith(says) and "\n" not in str(e.value)


def test_bad_runs_with_a_shard_name_runs(table1):
    with pytest.raises(pivot.SceneError, match=r"^runs=-5: allowed: 1 to 100000000$"):
        table1.montecarlo(runs=-5, shard=(1, 2))


def refusal(parts):
    with pytest.raises(pivot.SceneError) as e:
        pivot.merge_montecarlo(parts)
    assert "\n" not in str(e.value)
    return str(e.value)


def test_the_merge_refuses_parts_that_are_not_one_job_naming_the_problem(table1):
    p = [table1.montecarlo(runs=RUNS, seed=SEED, shard=(k, 7)) for k in range(1, 8)]
    other_seed = table1.montecarlo(runs=RUNS, seed=SEED + 1, shard=(2, 7))
    other_split = table1.montecarlo(runs=RUNS, seed=SEED, shard=(2, 5))
    other_runs = table1.montecarlo(runs=RUNS + 1, seed=SEED, shard=(2, 7))
    other_scene = table1.with_mu(3.0).montecarlo(runs=RUNS, seed=SEED, shard=(2, 7))
    assert refusal([p[0], other_seed]).startswith(
        "parts[1]: the seed differs from parts[0]'s (4 against 3)")
    assert refusal([p[0], other_split]).startswith(
        "parts[1]: the number of shards differs from parts[0]'s (5 against 7)")
    assert refusal([p[0], other_runs]).startswith(
        "parts[1]: the number of runs differs from parts[0]'s (71 against 70)")
    assert refusal([p[0], other_scene]).startswith("parts[1]: the scene differs from parts[0]'s")
    assert refusal(p + [p[3]]) == "parts[7]: shard 4/7 is given twice"
    # Every missing shard is named: rerun those and merge again.
    assert refusal([p[0], p[6]]) == ("5 of the 7 shards are missing or incomplete: 2/7 to 6/7; "
                                     "fly those and merge again")
    assert refusal([p[0], p[2], p[3], p[6]]) == (
        "3 of the 7 shards are missing or incomplete: 2/7, 5/7 to 6/7; fly those and merge again")
    assert refusal(p[:6]) == "shard 7/7 is missing (or incomplete: 0 of its 10 runs)"
    cut = json.loads(json.dumps(p[1]))
    del cut["shard"]["records"][-1]
    assert refusal([p[0], cut] + p[2:]) == "shard 2/7 is missing (or incomplete: 9 of its 10 runs)"


def test_the_merge_refuses_what_is_no_part():
    assert refusal([]) == "parts: empty; allowed: a list of the parts of one job, shards 1/N to N/N"
    assert refusal(5).startswith("parts: allowed: a list of the parts of one job")
    assert refusal(["{}"]).startswith("parts[0]: is of type str; allowed: a dict")
    assert refusal([{"job": 1}]).startswith(
        "parts[0]: not the JSON of a `pivot montecarlo --shard K/N --json` run")
    assert refusal([{"job": object()}]).startswith("parts[0]: holds a value of type object")


class Within:
    """An executor whose futures are waited on for `seconds` at most: a child that hangs fails
    the test instead of stalling it."""

    def __init__(self, pool, seconds):
        self.pool, self.seconds = pool, seconds

    def submit(self, fn, *args):
        future = self.pool.submit(fn, *args)
        return types.SimpleNamespace(result=lambda: future.result(timeout=self.seconds))


def test_distributed_montecarlo_on_a_process_pool_is_the_whole_job(table1, whole):
    # Forked after this process's own pool of threads ran (the fixture flew `whole`): the child
    # has none of those threads, and flies on its own. And spawned.
    for method in ("fork", "spawn"):
        pool = concurrent.futures.ProcessPoolExecutor(2, mp_context=multiprocessing.get_context(method))
        try:
            got = pivot.distributed.montecarlo(table1, executor=Within(pool, 120), shards=5,
                                               runs=RUNS, seed=SEED)
        except pivot.distributed.ShardsFailed:
            for process in pool._processes.values():  # a hung child would hold shutdown()
                process.kill()
            raise
        finally:
            pool.shutdown()
        assert bits(got) == bits(whole), method


class Recording:
    """An executor that runs each submitted call at once, recording the shards, and fails the
    shards in `fail`."""

    def __init__(self, fail=()):
        self.fail, self.shards = set(fail), []

    def submit(self, fn, *args):
        self.shards.append(args[-2])
        future = concurrent.futures.Future()
        if args[-2] in self.fail:
            future.set_exception(MemoryError("the worker ran out of memory"))
        else:
            future.set_result(fn(*pickle.loads(pickle.dumps(args))))
        return future


def test_bad_arguments_raise_before_any_shard_is_submitted(table1):
    executor = Recording()
    for kwargs, says in [
        (dict(shards=0), "shards=0: N (the number of shards) allowed: 1 to 1000000"),
        (dict(shards="4"), "shards='4': allowed: a whole number N >= 1"),
        (dict(shards=4, runs=-5), "runs=-5: allowed: 1 to 100000000"),
        (dict(shards=4, seed=-1), "seed=-1: allowed: 0 to 2^64 - 1"),
    ]:
        with pytest.raises(pivot.SceneError) as e:
            pivot.distributed.montecarlo(table1, executor=executor, **kwargs)
        assert str(e.value) == says
    with pytest.raises(pivot.SceneError, match=r"^scene=str: allowed: a pivot.Scene$"):
        pivot.distributed.montecarlo(str(TABLE1), executor=executor, shards=2)
    assert executor.shards == []


def test_failed_shards_are_reported_together_and_a_resume_flies_only_those(table1, whole):
    with pytest.raises(pivot.distributed.ShardsFailed) as e:
        pivot.distributed.montecarlo(table1, executor=Recording(fail={2, 5}), shards=6,
                                     runs=RUNS, seed=SEED)
    assert sorted(e.value.failed) == [2, 5] and len(e.value.parts) == 4
    assert str(e.value).startswith("2 of 6 shards failed (2/6, 5/6); the first: MemoryError")
    again = Recording()
    got = pivot.distributed.montecarlo(table1, executor=again, shards=6, runs=RUNS, seed=SEED,
                                       parts=e.value.parts)
    assert again.shards == [2, 5]
    assert bits(got) == bits(whole)


def test_an_edited_scene_travels_with_its_edits(table1):
    edited = table1.with_mu(5.0)
    got = pivot.distributed.montecarlo(edited, executor=Recording(), shards=3, runs=12, seed=1)
    assert bits(got) == bits(edited.montecarlo(runs=12, seed=1))


def test_the_docs_process_pool_recipe_gives_the_whole_job(tmp_path):
    assert_recipe_gives_the_job("### Python: a process pool", 40, tmp_path)
