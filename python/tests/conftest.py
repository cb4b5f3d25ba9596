"""Shared fixtures: the repository's scenes and the built `pivot` command line to compare with."""

import os
import subprocess
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
# The shipped scenes that plan, and those that show a refusal (named *-refused.toml).
SCENES = sorted(p for p in (ROOT / "scenes").glob("*.toml") if not p.stem.endswith("-refused"))
REFUSED = sorted((ROOT / "scenes").glob("*-refused.toml"))


@pytest.fixture(scope="session")
def cli():
    """Runs target/release/pivot (built by `cargo build --release` or `cargo test --release`)."""
    exe = Path(os.environ.get("PIVOT_CLI", ROOT / "target" / "release" / "pivot"))
    if not exe.is_file():
        pytest.skip(f"{exe} is not built: run `cargo build --release` first to compare with the CLI")

    def run(*args, check=True):
        return subprocess.run(
            [str(exe), *map(str, args)], capture_output=True, text=True, check=check, cwd=ROOT
        )

    return run
