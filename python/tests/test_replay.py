"""The HTML replay from Python: `Scene.to_html` is the page `pivot export --format html` writes,
and `examples/python/replay.ipynb`, executed headless by nbclient, holds the replay in its output;
with a browser (PIVOT_CHROMIUM, PIVOT_PLAYWRIGHT) that output plays in Chromium."""

import json
import os
import subprocess
from pathlib import Path

import pytest

import pivot
from conftest import ROOT

NOTEBOOK = ROOT / "examples" / "python" / "replay.ipynb"


def test_to_html_is_the_cli_page(cli, tmp_path):
    out = tmp_path / "replay.html"
    cli("export", ROOT / "scenes" / "default.toml", "--format", "html", "--out", out)
    scene = pivot.load_scene(ROOT / "scenes" / "default.toml")
    assert scene.to_html() == out.read_text(encoding="utf-8")


def test_the_closed_loop_page_is_the_cli_s(cli, tmp_path):
    out = tmp_path / "replay.html"
    scene_file = ROOT / "scenes" / "acc-dynamic-a.toml"
    cli("export", scene_file, "--format", "html", "--out", out, "--closed-loop")
    assert pivot.load_scene(scene_file).to_html(closed_loop=True) == out.read_text(encoding="utf-8")


def test_a_notebook_cell_holds_the_page_in_a_sandboxed_frame():
    scene = pivot.load_scene(ROOT / "scenes" / "default.toml")
    html = scene._repr_html_()
    assert html.startswith('<iframe class="pivot-replay" sandbox="allow-scripts"')
    # The whole page is inside the attribute, escaped: no tag of it opens in the notebook.
    assert html.count("<") == 2 and html.endswith('"></iframe>')
    doc = html.split('srcdoc="', 1)[1][: -len('"></iframe>')]
    assert '"' not in doc and "<" not in doc and ">" not in doc


def test_a_refused_scene_raises_the_cli_s_line():
    scene = pivot.load_scene(ROOT / "scenes" / "orbit-leo-refused.toml")
    with pytest.raises(pivot.SceneError, match="no duration flies this scene"):
        scene.to_html()


def executed_notebook(tmp_path):
    nbformat = pytest.importorskip("nbformat")
    nbclient = pytest.importorskip("nbclient")
    nb = nbformat.read(NOTEBOOK, as_version=4)
    nbclient.NotebookClient(nb, timeout=300, resources={"metadata": {"path": str(NOTEBOOK.parent)}}).execute()
    return nb


def test_the_example_notebook_runs_and_its_output_holds_the_replay(tmp_path):
    nb = executed_notebook(tmp_path)
    outputs = [o for cell in nb.cells if cell.cell_type == "code" for o in cell.outputs]
    assert not [o for o in outputs if o.output_type == "error"]
    frames = [o.data["text/html"] for o in outputs if "text/html" in o.get("data", {})]
    assert len(frames) == 1
    assert 'class="pivot-replay"' in frames[0] and "pivot-data" in frames[0]
    page = tmp_path / "notebook-output.html"
    page.write_text("<!DOCTYPE html><html><body>" + frames[0] + "</body></html>", encoding="utf-8")
    chromium, playwright = os.environ.get("PIVOT_CHROMIUM"), os.environ.get("PIVOT_PLAYWRIGHT")
    if not (chromium and playwright):
        pytest.skip("PIVOT_CHROMIUM and PIVOT_PLAYWRIGHT are not set: the output is not played")
    run = subprocess.run(
        ["node", str(ROOT / "tests" / "web" / "replay.mjs"), playwright, chromium, str(page),
         str(tmp_path / "shot.png"), "20000", "0", "40000"],
        capture_output=True, text=True, check=True,
    )
    result = json.loads(run.stdout)
    assert result["framed"] and result["errors"] == [] and result["requests"] == []
    assert result["duration"] == 40000 and result["played"] and result["canvas_colors"] > 50
    assert result["states"][1]["t"] == 40000
