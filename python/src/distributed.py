"""A Monte Carlo job spread over an executor: each shard flown where the executor runs it, the
parts merged here into what ``Scene.montecarlo()`` of the whole job returns, bit for bit
(docs/montecarlo.md, "Which engine").

Any executor whose ``submit(fn, *args)`` returns a future with ``result()`` will do: a
``concurrent.futures.ProcessPoolExecutor``, a ``dask.distributed.Client``, Ray's executor. The
scene travels as its TOML text (with its edits), so a worker needs only ``pip install pivot``,
not the scene's file.
"""

__all__ = ["montecarlo", "ShardsFailed"]


class ShardsFailed(RuntimeError):
    """Some shards raised (a worker lost for good, a machine out of memory). ``failed`` maps
    each failed shard's index K to its exception; ``parts`` holds the parts that came back:
    ``montecarlo(..., parts=e.parts)`` flies only the others."""

    def __init__(self, count, failed, parts):
        self.count, self.failed, self.parts = count, failed, parts
        names = ", ".join(f"{k}/{count}" for k in sorted(failed))
        first = failed[min(failed)]
        super().__init__(
            f"{len(failed)} of {count} shards failed ({names}); the first: "
            f"{type(first).__name__}: {first}; e.parts holds the {len(parts)} that came back, "
            "and montecarlo(..., parts=e.parts) flies only the others"
        )


def _scene(text, file, edits):
    """The scene of ``Scene._recipe()``: the text parsed, then each edit applied and checked as
    on the machine that made it (pickle rebuilds a Scene with this)."""
    import pivot

    scene = pivot.Scene.from_toml(text, file)
    for kind, value in edits:
        scene = getattr(scene, "with_" + kind)(value)
    return scene


def _run_shard(recipe, runs, seed, index, count):
    """What a worker runs: shard ``index`` of ``count`` of the job, its part (plain values).
    Importable by name, so pickle sends the name, not the code."""
    return _scene(*recipe).montecarlo(runs=runs, seed=seed, shard=(index, count))


def _index(part, i):
    """The shard a part of an earlier try flew (K of K/N)."""
    import pivot

    shard = (part.get("shard") or part.get("campaign_shard")) if isinstance(part, dict) else None
    if not isinstance(shard, dict) or not isinstance(shard.get("index"), int):
        raise pivot.SceneError(f"parts[{i}]: not a part of Scene.montecarlo(shard=...)")
    return shard["index"]


def montecarlo(scene, *, executor, shards, runs=None, seed=None, parts=()):
    """Flies ``scene``'s Monte Carlo job as ``shards`` shards submitted to ``executor``
    (``executor.submit(fn, *args)``) and merges them: the same dict, and the same floats, as
    ``scene.montecarlo(runs, seed)``. ``parts``: parts already flown (of an earlier try that
    raised ShardsFailed); their shards are not submitted again. Bad arguments raise SceneError
    before anything is submitted; shards that raise, ShardsFailed once every shard is done."""
    import pivot

    if not isinstance(scene, pivot.Scene):
        raise pivot.SceneError(f"scene={type(scene).__name__}: allowed: a pivot.Scene")
    pivot._check_montecarlo(runs, seed, shards)
    parts = list(parts)
    done = {_index(p, i) for i, p in enumerate(parts)}
    recipe = scene._recipe()
    futures = {
        k: executor.submit(_run_shard, recipe, runs, seed, k, shards)
        for k in range(1, shards + 1)
        if k not in done
    }
    failed = {}
    for k, future in futures.items():
        try:
            parts.append(future.result())
        except Exception as e:  # reported with every other shard's, once all are done
            failed[k] = e
    if failed:
        raise ShardsFailed(shards, failed, parts)
    return pivot.merge_montecarlo(parts)
