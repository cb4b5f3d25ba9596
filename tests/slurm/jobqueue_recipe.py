"""The dask-jobqueue recipe of docs/montecarlo.md ("Slurm through Dask"), run as a script with
fewer runs on the Slurm that tests/slurm/montecarlo.sh started; what it prints must be the
single-process job's numbers. Exit status 0: equal; 1: not; 77: skipped (no dask_jobqueue)."""

import re
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
RUNS = 60

try:
    import dask_jobqueue  # noqa: F401

    import pivot
except ImportError as e:
    print(f"dask-jobqueue recipe skipped: {e}")
    sys.exit(77)

text = (ROOT / "docs" / "montecarlo.md").read_text()
section = text.split("\n### Slurm through Dask: dask-jobqueue\n", 1)[1]
code = section.split("```python\n", 1)[1].split("\n```", 1)[0]
script = Path(sys.argv[1]) / "jobqueue_recipe_run.py"
script.write_text(re.sub(r"runs=[0-9_]+", f"runs={RUNS}", code))
# In the array's folder (its scenes/ links to the repository's), where Slurm writes the worker
# jobs' slurm-*.out.
out = subprocess.run([sys.executable, str(script)], cwd=Path(sys.argv[1]) / "job",
                     capture_output=True, text=True, timeout=300)
if out.returncode != 0:
    print(out.stderr[-3000:], file=sys.stderr)
    sys.exit(1)
w = pivot.load_scene(ROOT / "scenes" / "montecarlo-table1.toml").montecarlo(runs=RUNS, seed=1)
want = [str(w["runs"]), repr(w["fuel_used_total"]["mean"]), repr(w["fuel_used_total"]["p95"])]
if out.stdout.split() != want:
    print(f"the recipe printed {out.stdout.split()}, one process {want}", file=sys.stderr)
    sys.exit(1)
print(f"dask-jobqueue: the docs' SLURMCluster recipe ({RUNS} runs) equals one process")
