"""pivot from Python against the pivot command line: the same plans, flights and pixels."""

import csv
import json
import math
import threading
import time

import numpy as np
import pytest

import pivot
from conftest import REFUSED, ROOT, SCENES
from pngread import read_png

DEFAULT = ROOT / "scenes" / "default.toml"


@pytest.mark.parametrize("path", SCENES, ids=lambda p: p.name)
def test_plan_is_the_cli_json(cli, path, monkeypatch):
    relative = path.relative_to(ROOT)
    expected = json.loads(cli("plan", relative, "--json").stdout)
    monkeypatch.chdir(ROOT)  # the same spelling of the file's path, so that "file" agrees too
    assert pivot.load_scene(relative).plan() == expected


@pytest.mark.parametrize("path", REFUSED, ids=lambda p: p.name)
def test_a_refused_scene_raises_the_cli_s_one_line(path, monkeypatch):
    import subprocess

    relative = path.relative_to(ROOT)
    monkeypatch.chdir(ROOT)
    out = subprocess.run([str(ROOT / "target" / "release" / "pivot"), "plan", str(relative)],
                         capture_output=True, text=True)
    assert out.returncode == 2 and out.stdout == ""
    with pytest.raises(pivot.SceneError) as e:
        pivot.load_scene(relative).plan()
    assert out.stderr == f"error: {e.value}\n"


@pytest.mark.parametrize("name", ["default.toml", "acc-dynamic-a.toml", "fault-sc3-runs-dry.toml"])
def test_simulate_is_the_cli_csv(cli, tmp_path, name):
    out = tmp_path / "sim.csv"
    cli("simulate", f"scenes/{name}", "--csv", out)
    header = out.read_text().splitlines()[0].split(",")
    rows = [r for r in csv.reader(out.read_text().splitlines()[1:])]
    sim = pivot.load_scene(ROOT / "scenes" / name).simulate(closed_loop=True)
    n = len(sim["names"])
    assert sim["t"].shape == (len(rows),)
    assert sim["position"].shape == (len(rows), n, 3)
    assert sim["fuel"].shape == (len(rows), n)
    col = {h: i for i, h in enumerate(header)}
    value = lambda key: np.array([float(r[col[key]]) for r in rows])  # noqa: E731
    assert np.array_equal(sim["t"], value("t"))
    for k, axis in enumerate("xyz"):
        assert np.array_equal(sim["rotation_point"][:, k], value(f"rotation_point_{axis}"))
    for i, sc in enumerate(sim["names"]):
        for k, axis in enumerate("xyz"):
            assert np.array_equal(sim["position"][:, i, k], value(f"{sc}_{axis}"))
            assert np.array_equal(sim["velocity"][:, i, k], value(f"{sc}_v{axis}"))
            assert np.array_equal(sim["thrust"][:, i, k], value(f"{sc}_thrust_{axis}"))
        assert np.array_equal(sim["fuel"][:, i], value(f"{sc}_fuel"))


@pytest.mark.parametrize("name", ["default.toml", "acc-dynamic-a.toml", "jgcd-figure4a.toml"])
def test_the_plans_own_timeline_ends_where_the_plan_says(name):
    scene = pivot.load_scene(ROOT / "scenes" / name)
    plan = scene.plan()
    sim = scene.simulate(closed_loop=False)
    assert sim["names"] == scene.names
    assert sim["t"][0] == 0.0
    assert math.isclose(sim["t"][-1], plan["duration_total"], rel_tol=1e-12)
    assert np.all(np.diff(sim["t"]) > 0)
    finals = plan["rotations"][-1]["spacecraft"]
    for i, sc in enumerate(finals):
        assert math.isclose(sim["fuel"][-1, i], sc["fuel_final"], rel_tol=1e-9, abs_tol=1e-12)
    # A rotation keeps every distance to the rotation point (a rigid formation).
    start = np.linalg.norm(sim["position"][0] - sim["position"][0][0], axis=1)
    end = np.linalg.norm(sim["position"][-1] - sim["position"][-1][0], axis=1)
    assert np.allclose(start, end, rtol=1e-9, atol=1e-9)


def test_edits_plan_as_the_edited_file(cli, tmp_path):
    text = DEFAULT.read_text()
    edited = pivot.Scene.from_toml(text, name="x.toml").with_mu(1e5)
    got = edited.plan()
    assert got["mu"] == 1e5
    lines = [ln for ln in text.splitlines() if not ln.strip().startswith("mu ")]
    at = lines.index("[plan]")
    lines.insert(at + 1, "mu = 1e5")
    (tmp_path / "x.toml").write_text("\n".join(lines) + "\n")
    expected = json.loads(cli("plan", tmp_path / "x.toml", "--json").stdout)
    got.pop("file"), expected.pop("file")
    assert got == expected


def test_a_falling_mass_plan_states_the_masses_and_the_thrust_used():
    text = DEFAULT.read_text().replace("mass = 50.0", "dry_mass = 49.0")
    got = pivot.Scene.from_toml(text, name="rocket.toml").plan()
    assert got["hardware"] == {"mass": "rocket", "thrust": "any_direction"}
    sc3 = next(s for s in got["spacecraft"] if s["name"] == "SC3")
    assert sc3["mass_initial"] == 50.0
    assert sc3["mass_final"] == pytest.approx(50.0 - sc3["fuel_used"], abs=1e-12)
    assert all(0.0 < s["thrust_capability_used"] <= 1.0 + 1e-12 for s in got["spacecraft"])
    assert "hardware" not in pivot.Scene.from_toml(DEFAULT.read_text(), name="d.toml").plan()


def test_same_positions_same_plan():
    scene = pivot.load_scene(DEFAULT)
    moved = scene.with_positions(scene.positions)
    assert moved.plan() == scene.plan()
    shifted = scene.with_positions(scene.positions + [10.0, 0.0, 0.0])
    assert np.allclose(shifted.positions, scene.positions + [10.0, 0.0, 0.0])
    point = shifted.with_rotation_point([1.0, 2.0, 0.0]).plan()["rotations"][0]["rotation_point"]
    assert point == [1.0, 2.0, 0.0]


def test_errors_name_the_field(cli, tmp_path):
    scene = pivot.load_scene(DEFAULT)
    cases = [
        (lambda: scene.with_mu(-1.0), "plan.mu"),
        (lambda: scene.with_mu(float("nan")), "plan.mu"),
        (lambda: scene.with_rotation_point([math.inf, 0, 0]), "plan.rotation_point"),
        (lambda: scene.with_rotation_point([1.0, 2.0]), "point"),
        (lambda: scene.with_positions(np.zeros((2, 3))), "spacecraft.position"),
        (lambda: scene.with_positions(np.zeros((len(scene.names), 2))), "positions"),
        (lambda: scene.with_positions(np.zeros((len(scene.names), 3))), ".position"),
        (lambda: pivot.Scene.from_toml("name = 3", name="bad.toml"), "bad.toml"),
        (lambda: pivot.load_scene(tmp_path / "missing.toml"), "missing.toml: (file)"),
        (lambda: scene.render(t=-1.0, size=(64, 36)), "t=-1: allowed"),
        (lambda: scene.render(t=0.0, size=(1, 1)), "size=1x1: allowed"),
        (lambda: scene.render(t=0.0, size=(0, 0)), "size=0x0: allowed"),
        (lambda: scene.render(t=0.0, backend="metal"), "backend="),
        (lambda: scene.montecarlo(runs=0), "runs=0: allowed"),
        (lambda: scene.montecarlo(runs=-5), "runs=-5: allowed"),
        (lambda: scene.montecarlo(seed=-1), "seed=-1: allowed"),
        (lambda: scene.campaign(), "campaign"),
    ]
    for call, field in cases:
        with pytest.raises(pivot.SceneError) as e:
            call()
        assert isinstance(e.value, ValueError)
        assert field in str(e.value), str(e.value)
        assert "\n" not in str(e.value)
        # A keyword argument is named as Python spells it, never as the command line's flag.
        assert "--" not in str(e.value).split(":")[0], str(e.value)
    # The message is the command line's own line.
    bad = tmp_path / "bad.toml"
    bad.write_text(DEFAULT.read_text().replace("[plan]", "[plan]\nmu = -1.0", 1))
    with pytest.raises(pivot.SceneError) as e:
        pivot.load_scene(bad)
    run = cli("plan", bad, check=False)
    assert run.returncode == 2
    assert run.stderr.strip() == f"error: {e.value}"


def render_or_skip(call):
    try:
        return call()
    except RuntimeError as e:
        pytest.skip(f"no graphics adapter here: {e}")


def test_render_is_the_cli_still(cli, tmp_path):
    scene = pivot.load_scene(DEFAULT)
    t = scene.plan()["duration_total"] * 0.4
    img = render_or_skip(lambda: scene.render(t=t, size=(160, 90), backend="gl"))
    assert img.dtype == np.uint8 and img.shape == (90, 160, 4)
    cli("render", "scenes/default.toml", "--at", repr(t), "--size", "160x90", "--backend", "gl",
        "--out", tmp_path)
    assert np.array_equal(img, read_png(tmp_path / "still.png"))
    assert len(np.unique(img.reshape(-1, 4), axis=0)) > 10  # a picture, not a blank


def test_render_sequence_writes_the_frames(tmp_path):
    scene = pivot.load_scene(DEFAULT)
    line = render_or_skip(
        lambda: scene.render_sequence(tmp_path, frames=3, size=(64, 36), backend="gl")
    )
    assert "rendered 3 frames" in line
    frames = sorted(p.name for p in tmp_path.glob("frame_*.png"))
    assert frames == ["frame_0000.png", "frame_0001.png", "frame_0002.png"]
    last = scene.render(t=scene.plan()["duration_total"], size=(64, 36), backend="gl")
    assert np.array_equal(read_png(tmp_path / "frame_0002.png"), last)


def test_campaign_is_the_cli_json(cli):
    path = "scenes/campaign-acc-planar.toml"
    expected = json.loads(cli("campaign", path, "--json").stdout)
    assert pivot.load_scene(ROOT / path).campaign() == expected


def test_montecarlo_is_the_cli_json_and_csv(cli, tmp_path):
    path = "scenes/montecarlo-table1.toml"
    run = cli("montecarlo", path, "--runs", 20, "--seed", 7, "--json", "--csv", tmp_path / "r.csv")
    expected = json.loads(run.stdout)
    got = pivot.load_scene(ROOT / path).montecarlo(runs=20, seed=7)
    records = got.pop("records")
    assert got == expected
    rows = list(csv.DictReader((tmp_path / "r.csv").read_text().splitlines()))
    assert np.array_equal(records["run"], [int(r["run"]) for r in rows])
    assert np.array_equal(records["fuel_used_total"], [float(r["fuel_used_total"]) for r in rows])
    names = [s["spacecraft"] for s in got["fuel_used"]]
    assert records["fuel_used"].shape == (20, len(names))
    for i, n in enumerate(names):
        assert np.array_equal(records["fuel_used"][:, i], [float(r[f"{n}_fuel_used"]) for r in rows])
        assert np.array_equal(records["dry"][:, i], [r[f"{n}_dry_at"] != "" for r in rows])


SWARM = """
name = "swarm for the GIL test"
[defaults]
mass = 100.0
max_thrust = 700e-6
fuel = 1.0
gamma = 0.000088673
[random_spacecraft]
count = {count}
seed = 7
extent = [1000.0, 1000.0, 100.0]
[[rotation]]
axis = [0.0, 0.0, 1.0]
angle_deg = 90.0
duration = 80000.0
[plan]
model = "jgcd"
mu = 100.0
"""


def test_a_long_call_releases_the_gil():
    # While one thread flies a long closed loop (two million RK4 steps, few samples, so that
    # turning the result into arrays takes no time), this thread keeps running Python: with the
    # GIL held it could not run at all until the flight came back. (A plan of a large formation
    # would not do: reading its JSON back into a dict holds the GIL for a good part of the call.)
    text = DEFAULT.read_text() + "\n[simulation]\nsteps = 2000000\nsample_every = 100000\n"
    scene = pivot.Scene.from_toml(text, name="long.toml")
    done, span = threading.Event(), {}

    def fly():
        span["start"] = time.perf_counter()
        scene.simulate(closed_loop=True)
        span["end"] = time.perf_counter()
        done.set()

    worker = threading.Thread(target=fly)
    worker.start()
    ticks = []
    while not done.is_set():
        ticks.append(time.perf_counter())
        time.sleep(0.001)
    worker.join()
    inside = [t for t in ticks if span["start"] < t < span["end"]]
    duration = span["end"] - span["start"]
    assert duration > 0.2, f"the flight took {duration:.3f} s: too short to tell"
    assert len(inside) >= 10, f"{len(inside)} ticks during a {duration:.2f} s flight"
    gaps = np.diff([span["start"], *inside, span["end"]])
    assert gaps.max() < 0.5 * duration, f"longest pause {gaps.max():.3f} s of {duration:.3f} s"


def test_a_flight_too_large_to_keep_is_a_scene_error():
    # 10^5 spacecraft at the default sampling would keep ~2 * 10^8 samples (18 GB): refused
    # like the CLI (one line naming simulation.sample_every) before anything is planned; the
    # plan itself (closed_loop=False) keeps only the plan's own samples and is not refused.
    scene = pivot.Scene.from_toml(SWARM.format(count=100_000), name="swarm.toml")
    with pytest.raises(pivot.SceneError) as e:
        scene.simulate(closed_loop=True)
    message = str(e.value)
    assert message.startswith("swarm.toml: simulation.sample_every:"), message
    assert "raise it to at least 41" in message and "\n" not in message
