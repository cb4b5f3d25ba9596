"""pivot: plans, simulates and renders fuel-optimal rotations of spacecraft formations.

Every value comes from the pivot crate itself: ``Scene.plan()`` is the JSON of
``pivot plan --json``, ``Scene.simulate()`` the samples of ``pivot simulate --csv``,
``Scene.render()`` the still of ``pivot render --at``.
"""

from os import PathLike
from types import ModuleType
from typing import Any, Dict, Iterable, List, Optional, Sequence, Tuple, Union

import numpy as np
import numpy.typing as npt

__version__: str

class SceneError(ValueError):
    """A scene or an argument that cannot be used; str(e) is the command line's one line:
    the file (or the argument), the field and what is allowed."""

def load_scene(path: Union[str, "PathLike[str]"]) -> Scene:
    """Reads and validates a scene file (TOML, docs/scenes.md); raises SceneError."""

def merge_montecarlo(parts: Iterable[Dict[str, Any]]) -> Dict[str, Any]:
    """Merges the parts of one Monte Carlo job (``Scene.montecarlo(shard=...)``'s, or the parsed
    JSON of ``pivot montecarlo --shard K/N --json``, in any order) into what
    ``Scene.montecarlo()`` of the whole job returns, bit for bit. Raises SceneError naming the
    part that is not of the job, a shard given twice, or every shard that is missing."""

distributed: ModuleType
"""``pivot.distributed`` (pure Python): ``montecarlo(scene, *, executor, shards, runs=None,
seed=None, parts=())`` submits the job's shards to ``executor`` (``submit(fn, *args)``: a
``ProcessPoolExecutor``, a ``dask.distributed.Client``) and merges them into
``scene.montecarlo(runs, seed)``; ``ShardsFailed`` (a RuntimeError with ``failed``, shard index
to exception, and ``parts``, those that came back)."""

class Scene:
    """A validated scene. Immutable: the ``with_*`` methods return a new, re-validated scene."""

    @staticmethod
    def from_toml(text: str, name: str = "x.toml") -> Scene:
        """Parses and validates scene text; ``name`` stands for the file in messages."""
    @property
    def name(self) -> str:
        """The scene's name."""
    @property
    def file(self) -> str:
        """The file it was read from (or the name given to ``from_toml``)."""
    @property
    def names(self) -> List[str]:
        """The spacecraft's names, in the scene's order."""
    @property
    def positions(self) -> npt.NDArray[np.float64]:
        """The spacecraft's positions (m), shape (N, 3)."""
    def with_mu(self, mu: float) -> Scene:
        """This scene with ``plan.mu`` set; raises SceneError naming ``plan.mu``."""
    def with_rotation_point(self, point: Union[Sequence[float], npt.ArrayLike]) -> Scene:
        """This scene with the fixed rotation point ``plan.rotation_point`` = [x, y, z] (m)."""
    def with_positions(self, positions: npt.ArrayLike) -> Scene:
        """This scene with every spacecraft's position from an (N, 3) array (m)."""
    def plan(self) -> Dict[str, Any]:
        """Plans the scene: exactly the keys and values of ``pivot plan --json``."""
    def simulate(self, closed_loop: bool = True) -> Dict[str, Any]:
        """The flight (or, closed_loop=False, the plan) sampled: "t" (T,), "position",
        "velocity", "thrust" (T, N, 3), "fuel" (T, N), "rotation_point" (T, 3) float64
        arrays, and "names" (list of N str)."""
    def render(
        self,
        t: float,
        size: Optional[Tuple[int, int]] = None,
        backend: str = "auto",
        closed_loop: bool = False,
    ) -> npt.NDArray[np.uint8]:
        """One still at maneuver time ``t`` (s) as ``pivot render --at``: (height, width, 4)
        RGBA. Raises RuntimeError when no graphics adapter is found."""
    def render_sequence(
        self,
        out: Union[str, "PathLike[str]"],
        frames: Optional[int] = None,
        size: Optional[Tuple[int, int]] = None,
        backend: str = "auto",
        closed_loop: bool = False,
    ) -> str:
        """Writes out/frame_0000.png ... as ``pivot render``; returns the line it prints."""
    def to_html(self, closed_loop: bool = False) -> str:
        """The maneuver as one self-contained HTML page that plays it offline in any browser,
        as ``pivot export --format html`` writes it."""
    def _repr_html_(self) -> str:
        """The replay in a notebook cell: the page in a sandboxed iframe."""
    def campaign(self) -> Dict[str, Any]:
        """Runs the scene's [campaign]: the JSON of ``pivot campaign --json``."""
    def montecarlo(
        self,
        runs: Optional[int] = None,
        seed: Optional[int] = None,
        shard: Optional[Tuple[int, int]] = None,
    ) -> Dict[str, Any]:
        """The JSON of ``pivot montecarlo --json`` plus "records": per-run numpy arrays
        ("run", "fuel_used_total", "final_attitude_error_deg" (R,); "fuel_initial",
        "fuel_used", "final_position_error", "max_tracking_error" (R, N) float64; "dry" (R, N)
        bool). With ``shard=(k, n)`` (1 <= k <= n), only shard k of n: its part, the JSON of
        ``--shard K/N --json`` as plain values (no arrays), for ``merge_montecarlo``."""
    def __reduce__(self) -> Tuple[Any, Tuple[str, str, List[Tuple[str, Any]]]]:
        """Pickled as its TOML text, file name and edits."""
