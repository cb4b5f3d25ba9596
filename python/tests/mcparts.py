"""Helpers of the Monte Carlo shard tests: results compared bit for bit, and the docs' recipes."""

import re
import subprocess
import sys

import numpy as np

import pivot
from conftest import ROOT

TABLE1 = ROOT / "scenes" / "montecarlo-table1.toml"
CAMPAIGN = ROOT / "scenes" / "montecarlo-campaign-acc-planar.toml"


def bits(x):
    """`x` with every float as its exact bits (float.hex) and every array as its dtype, shape and
    bytes: two results are equal bit for bit where their bits() are equal."""
    if isinstance(x, dict):
        return {k: bits(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [bits(v) for v in x]
    if isinstance(x, float):
        return x.hex()
    if isinstance(x, np.ndarray):
        return (x.dtype.str, x.shape, x.tobytes())
    return x


def doc_recipe(heading, runs):
    """The ```python block under `heading` in docs/montecarlo.md, its `runs=` set to `runs` (the
    tests fly fewer runs than the recipe)."""
    text = (ROOT / "docs" / "montecarlo.md").read_text()
    section = text.split(f"\n{heading}\n", 1)[1]
    code = section.split("```python\n", 1)[1].split("\n```", 1)[0]
    assert "runs=" in code, f"no runs= in the recipe under {heading}"
    return re.sub(r"runs=[0-9_]+", f"runs={runs}", code)


def run_recipe(code, tmp_path, timeout=300):
    """Runs a recipe as a script (it has its `__main__` guard) in the repository's root; returns
    what it printed."""
    script = tmp_path / "recipe.py"
    script.write_text(code)
    out = subprocess.run([sys.executable, str(script)], cwd=ROOT, capture_output=True, text=True,
                         timeout=timeout)
    assert out.returncode == 0, out.stderr
    return out.stdout


def assert_recipe_gives_the_job(heading, runs, tmp_path):
    """The docs' recipe under `heading`, flown with `runs` runs, prints the single-process job's
    run count and the mean and p95 of its total fuel (seed 1, as the recipes)."""
    printed = run_recipe(doc_recipe(heading, runs), tmp_path)
    w = pivot.load_scene(TABLE1).montecarlo(runs=runs, seed=1)
    assert printed.split() == [str(w["runs"]), repr(w["fuel_used_total"]["mean"]),
                               repr(w["fuel_used_total"]["p95"])]
