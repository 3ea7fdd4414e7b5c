"""graspy.view: the HTML page (self-contained, renders in a headless browser) and the PNG picture
of planned grasps, and `graspy plan --view/--png`."""

from __future__ import annotations

import re
import shutil
import subprocess
import sys
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from conftest import OBJECTS, run_cli
from graspy.errors import InputError
from graspy.hands import load_hand
from graspy.mesh import load_mesh
from graspy.plan import PlanOptions, plan

pytest.importorskip("plotly")
pytest.importorskip("matplotlib")

from graspy import view  # noqa: E402

GRASPS = 6
CHROMIUM_NAMES = ("chromium", "chromium-browser", "google-chrome", "google-chrome-stable")
PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"


@pytest.fixture(scope="module")
def cup() -> tuple[dict[str, Any], Any, Any]:
    mesh = load_mesh(str(OBJECTS / "cup.obj"))
    hand = load_hand("generic")
    document = plan(mesh, hand=hand, options=PlanOptions(samples=400, top=GRASPS))
    assert len(document["grasps"]) == GRASPS
    return document, mesh, hand


@pytest.fixture(scope="module")
def cup_html(cup: tuple[dict[str, Any], Any, Any], tmp_path_factory: pytest.TempPathFactory) -> Path:
    document, mesh, hand = cup
    path = tmp_path_factory.mktemp("view") / "cup.html"
    view.write_html(document, mesh, hand, path, inputs=[str(OBJECTS / "cup.obj")])
    return path


def _without_scripts(text: str) -> str:
    """The page less the bodies of its inline scripts (plotly.js's bundle names URLs it never
    fetches for 3-D plots, such as its default topojson location)."""
    return re.sub(r"(<script\b[^>]*>).*?(</script>)", r"\1\2", text, flags=re.S | re.I)


def _figure_data(text: str) -> str:
    """The inline script that draws the figure (the last one, after the plotly.js bundle)."""
    scripts = re.findall(r"<script\b[^>]*>(.*?)</script>", text, flags=re.S | re.I)
    drawing = [s for s in scripts if "newPlot" in s and "plotly.js v" not in s[:200]]
    assert drawing, "no Plotly.newPlot call in the page"
    return drawing[-1]


# -- geometry -----------------------------------------------------------------------------------


@pytest.mark.parametrize("name", ["generic", "panda", "barrett", "ramcip"])
def test_finger_boxes_sit_on_the_core_fingers_lines(name: str) -> None:
    hand = load_hand(name)
    opening = 0.6 * hand.max_opening
    boxes = view.hand_boxes(hand, opening)
    fingers = hand.core.fingers(opening)
    assert len(boxes) == len(fingers) + (hand.palm is not None)
    for box, finger in zip(boxes, fingers):
        origin, direction = finger[:3], finger[3:]
        centre, half = np.asarray(box.center), np.asarray(box.half_extents)
        assert half == pytest.approx([hand.finger_length / 2, hand.finger_thickness / 2, hand.finger_width / 2])
        # Inner face through the finger's line, box on the side away from the closing direction.
        inner = centre[1] + np.sign(direction[1]) * half[1]
        assert inner == pytest.approx(origin[1])
        assert np.sign(centre[1] - origin[1]) == -np.sign(direction[1])
        assert centre[2] == pytest.approx(origin[2])
        # The pad reaches finger_width / 2 past the origin along the approach.
        assert centre[0] + half[0] == pytest.approx(hand.finger_width / 2)
        assert centre[0] - half[0] == pytest.approx(-hand.finger_length + hand.finger_width / 2)
    if hand.palm is not None:
        palm = boxes[-1]
        assert palm.center[0] + palm.half_extents[0] == pytest.approx(-hand.finger_length + hand.finger_width / 2)
        assert 2 * np.asarray(palm.half_extents) == pytest.approx(hand.palm.size)


def test_spread_fingers_turn_about_the_approach_axis() -> None:
    hand = load_hand("barrett")
    straight = view.hand_boxes(hand, 0.1)
    spread = view.hand_boxes(hand, 0.1, finger_spread=0.6)
    assert spread[0] == straight[0]  # the thumb stays
    assert spread[1].roll == pytest.approx(0.3) and spread[2].roll == pytest.approx(-0.3)
    for a, b in zip(straight[1:3], spread[1:3]):
        assert np.linalg.norm(a.center[1:]) == pytest.approx(np.linalg.norm(b.center[1:]))


def test_boxes_are_placed_by_the_grasp_pose(cup: tuple[dict[str, Any], Any, Any]) -> None:
    document, _, hand = cup
    drawn = view.drawn_grasps(document, hand, top=2)
    assert [g.index for g in drawn] == [0, 1]
    grasp = document["grasps"][0]
    pose = np.asarray(grasp["T_object_gripper"])
    local = (drawn[0].vertices - pose[:3, 3]) @ pose[:3, :3]
    lo, hi = local.min(axis=0), local.max(axis=0)
    assert hi[0] == pytest.approx(hand.finger_width / 2)
    assert lo[0] == pytest.approx(-hand.finger_length + hand.finger_width / 2 - hand.palm.size[0])
    assert hi[1] == pytest.approx(max(grasp["width"] / 2 + hand.finger_thickness, hand.palm.size[1] / 2))
    assert np.asarray(drawn[0].contacts) == pytest.approx(np.asarray(grasp["contacts"]))


def test_top_is_capped_and_checked(cup: tuple[dict[str, Any], Any, Any]) -> None:
    document, _, hand = cup
    many = dict(document, grasps=document["grasps"] * 20)
    assert len(view.drawn_grasps(many, hand)) == view.MAX_HTML_GRASPS
    assert len(view.drawn_grasps(many, hand, limit=view.MAX_PNG_GRASPS)) == view.MAX_PNG_GRASPS
    assert len(view.drawn_grasps(document, hand, top=3)) == 3
    assert view.drawn_grasps(document, hand, top=0) == []
    with pytest.raises(InputError, match="top"):
        view.drawn_grasps(document, hand, top=-1)


# -- (a) the HTML page --------------------------------------------------------------------------


def test_html_is_self_contained_with_the_mesh_and_one_gripper_per_grasp(cup_html: Path) -> None:
    text = cup_html.read_text(encoding="utf-8")
    assert text.lstrip().lower().startswith(("<html", "<!doctype html"))
    assert len(text) > 1_000_000, "plotly.js is not inlined"
    outside = _without_scripts(text)
    assert not re.search(r"<script\b[^>]*\bsrc\s*=", text, flags=re.I)
    assert not re.search(r"<link\b", outside, flags=re.I)
    assert "cdn.plot.ly" not in outside and "http://" not in outside and "https://" not in outside
    data = _figure_data(text)
    assert "cdn.plot.ly" not in data
    names = re.findall(r'"name"\s*:\s*"([^"]*)"', data)
    assert names.count("mesh") == 1
    grippers = [n for n in names if re.fullmatch(r"grasp #\d+", n)]
    assert grippers == [f"grasp #{i}" for i in range(GRASPS)]
    assert view.COLORBAR_TITLE in data
    for needle in ("rank 1 of", "strategy: ", "score: ", "epsilon: ", "force closure: "):
        assert needle in data


def test_html_grippers_are_coloured_by_score(cup: tuple[dict[str, Any], Any, Any]) -> None:
    document, mesh, hand = cup
    fig = view.figure(document, mesh, hand)
    grippers = [t for t in fig.data if t.type == "mesh3d" and t.name.startswith("grasp #")]
    assert len(grippers) == GRASPS
    values = [float(t.intensity[0]) for t in grippers]
    scores = [g["scores"]["score"] for g in document["grasps"]]
    assert values == pytest.approx(scores)
    assert fig.layout.coloraxis.cmin == pytest.approx(min(scores))
    assert fig.layout.coloraxis.cmax == pytest.approx(max(scores))
    assert all(t.coloraxis == "coloraxis" for t in grippers)


def test_html_of_a_document_without_grasps(cup: tuple[dict[str, Any], Any, Any], tmp_path: Path) -> None:
    document, mesh, hand = cup
    path = tmp_path / "empty.html"
    view.write_html(dict(document, grasps=[]), mesh, hand, path, inputs=[])
    assert "no grasps" in path.read_text(encoding="utf-8")


def test_writers_refuse_to_overwrite_an_input(cup: tuple[dict[str, Any], Any, Any], tmp_path: Path) -> None:
    document, mesh, hand = cup
    source = tmp_path / "cup.obj"
    shutil.copy(OBJECTS / "cup.obj", source)
    before = source.read_bytes()
    for write in (view.write_html, view.write_png):
        with pytest.raises(InputError, match="refusing to overwrite an input file"):
            write(document, mesh, hand, source, inputs=[str(source)])
    assert source.read_bytes() == before
    assert sorted(p.name for p in tmp_path.iterdir()) == ["cup.obj"]  # no temporary file left


def test_missing_extra_is_a_one_line_input_error(
    cup: tuple[dict[str, Any], Any, Any], tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    document, mesh, hand = cup
    for name in ("plotly", "plotly.graph_objects", "plotly.io", "matplotlib", "matplotlib.figure"):
        monkeypatch.setitem(sys.modules, name, None)
    for write, package in ((view.write_html, "plotly"), (view.write_png, "matplotlib")):
        with pytest.raises(InputError) as error:
            write(document, mesh, hand, tmp_path / "out", inputs=[])
        message = str(error.value)
        assert package in message and "pip install 'graspy[view]'" in message and "\n" not in message
    assert not list(tmp_path.iterdir())


# -- (b) the page renders in a headless browser -------------------------------------------------


def _chromium() -> str:
    for name in CHROMIUM_NAMES:
        found = shutil.which(name)
        if found:
            return found
    pytest.skip(f"no headless browser found (looked for {', '.join(CHROMIUM_NAMES)}); .ci/run installs chromium")


def _run_chromium(page: Path, profile: Path, *args: str) -> subprocess.CompletedProcess[bytes]:
    command = [
        _chromium(),
        "--headless=new",
        "--no-sandbox",
        "--disable-gpu",
        "--enable-unsafe-swiftshader",
        "--use-angle=swiftshader",
        "--no-first-run",
        "--disable-extensions",
        "--disable-dev-shm-usage",
        f"--user-data-dir={profile}",
        # Every network request fails: the page must draw from the file alone.
        "--proxy-server=http://127.0.0.1:9",
        "--proxy-bypass-list=<-loopback>",
        "--virtual-time-budget=10000",
        *args,
        page.resolve().as_uri(),
    ]
    proc = subprocess.run(command, capture_output=True, timeout=90)
    assert proc.returncode == 0, proc.stderr.decode(errors="replace")[-2000:]
    return proc


def test_html_renders_in_headless_chromium(cup_html: Path, tmp_path: Path) -> None:
    proc = _run_chromium(cup_html, tmp_path / "profile", "--dump-dom")
    dom = _without_scripts(proc.stdout.decode("utf-8", errors="replace"))
    # plotly ran and built its figure: the SVG layers, the WebGL scene's canvas, the colour bar
    # and the legend, and did not fall back to its "WebGL is not supported" notice.
    assert 'class="plotly-graph-div js-plotly-plot"' in dom
    assert 'class="main-svg"' in dom
    scene = re.search(r'<div[^>]*class="gl-container"[^>]*>(.*?)</div>', dom, flags=re.S)
    assert scene and "<canvas" in scene.group(1), "no WebGL canvas in the 3-D scene"
    assert re.search(r'class="cbtitle".*?' + re.escape(view.COLORBAR_TITLE), dom, flags=re.S)
    assert len(re.findall(r'class="legendtext"[^>]*>grasp #\d+<', dom)) == GRASPS
    assert "WebGL is not supported" not in dom and "webgl-not-supported" not in dom.lower()


def _read_png(path: Path) -> np.ndarray:
    assert path.read_bytes()[:8] == PNG_SIGNATURE
    image = pytest.importorskip("matplotlib.image")
    pixels = np.asarray(image.imread(str(path)))
    assert pixels.ndim == 3 and pixels.shape[2] in (3, 4)
    rgb = pixels[:, :, :3]
    if rgb.dtype != np.uint8:
        rgb = np.round(rgb * 255).astype(np.uint8)
    return rgb


def _distinct(rgb: np.ndarray) -> int:
    flat = rgb.reshape(-1, 3).astype(np.int64)
    return len(np.unique(flat[:, 0] << 16 | flat[:, 1] << 8 | flat[:, 2]))


def test_html_screenshot_in_headless_chromium_is_not_blank(cup_html: Path, tmp_path: Path) -> None:
    shot = tmp_path / "shot.png"
    _run_chromium(cup_html, tmp_path / "profile", f"--screenshot={shot}", "--window-size=1000,800")
    rgb = _read_png(shot)
    assert rgb.shape[:2] == (800, 1000)
    # The 3-D scene (WebGL) fills the middle of the page; the legend is at the left and the
    # colour bar (SVG) at the right, so this crop is drawn by WebGL alone.
    scene = rgb[150:650, 150:800].astype(np.int64)
    flat = scene.reshape(-1, 3)
    _, counts = np.unique(flat[:, 0] << 16 | flat[:, 1] << 8 | flat[:, 2], return_counts=True)
    # Not one flat colour (a blank page, or plotly's grey "WebGL is not supported" notice).
    assert counts.max() / counts.sum() < 0.9, "the 3-D scene is one flat colour"
    assert len(counts) > 100
    # Viridis-coloured grippers fill part of the scene (saturated pixels; the notice's text
    # alone makes under 2 %).
    saturated = (scene.max(axis=2) - scene.min(axis=2) > 40).mean()
    assert saturated > 0.05, f"only {saturated:.1%} of the scene is coloured"


# -- (c) the PNG picture ------------------------------------------------------------------------


def test_png_is_a_valid_picture_that_is_not_blank(cup: tuple[dict[str, Any], Any, Any], tmp_path: Path) -> None:
    document, mesh, hand = cup
    path = tmp_path / "cup.png"
    view.write_png(document, mesh, hand, path, inputs=[str(OBJECTS / "cup.obj")])
    rgb = _read_png(path)
    assert rgb.shape[0] > 300 and rgb.shape[1] > 300
    assert _distinct(rgb) > 100
    assert (rgb.astype(np.int64).sum(axis=2) < 3 * 245).mean() > 0.05


def test_png_of_a_three_finger_hand(tmp_path: Path) -> None:
    mesh = load_mesh(str(OBJECTS / "block.obj"))
    hand = load_hand("ramcip")
    centre = mesh.vertices.mean(axis=0)
    pose = np.eye(4)
    pose[:3, :3] = [[0, 0, 1], [0, 1, 0], [-1, 0, 0]]  # approach -z, close along y
    pose[:3, 3] = centre
    document = {
        "grasps": [
            {
                "T_object_gripper": pose.tolist(),
                "opening": 0.08,
                "finger_spread": 0.4,
                "strategy": "test",
                "contacts": [centre.tolist()],
                "scores": {"score": None, "force_closure": False, "epsilon": 0.0},
            }
        ]
    }
    drawn = view.drawn_grasps(document, hand)
    assert len(drawn[0].vertices) == 8 * 4  # thumb, two fingers, palm
    assert "force closure: no" in drawn[0].details
    view.write_png(document, mesh, hand, tmp_path / "ramcip.png", inputs=[])
    view.write_html(document, mesh, hand, tmp_path / "ramcip.html", inputs=[])
    assert _distinct(_read_png(tmp_path / "ramcip.png")) > 50


# -- (d) through the CLI ------------------------------------------------------------------------


def test_plan_writes_the_view_and_the_picture(tmp_path: Path) -> None:
    html, png = tmp_path / "out.html", tmp_path / "out.png"
    result = run_cli("plan", "objects/cup.obj", "--top", "3", "--view", str(html), "--png", str(png), "-q")
    assert result.code == 0, result.stderr
    text = html.read_text(encoding="utf-8")
    names = re.findall(r'"name"\s*:\s*"(grasp #\d+)"', _figure_data(text))
    assert names == ["grasp #0", "grasp #1", "grasp #2"]
    assert png.read_bytes()[:8] == PNG_SIGNATURE
    assert sorted(p.name for p in tmp_path.iterdir()) == ["out.html", "out.png"]


def test_plan_view_refuses_to_overwrite_the_input_mesh(tmp_path: Path) -> None:
    mesh = tmp_path / "cup.obj"
    shutil.copy(OBJECTS / "cup.obj", mesh)
    before = mesh.read_bytes()
    for flag in ("--view", "--png"):
        result = run_cli("plan", str(mesh), "--top", "2", flag, str(mesh), "-q")
        assert result.code == 2, result.stderr
        assert "Traceback" not in result.stderr
        lines = result.stderr.strip().splitlines()
        assert len(lines) == 1 and "refusing to overwrite an input file" in lines[0], result.stderr
        assert mesh.read_bytes() == before
    assert sorted(p.name for p in tmp_path.iterdir()) == ["cup.obj"]


def test_outputs_get_the_usual_file_mode(tmp_path: Path) -> None:
    """An atomically written output is readable as a plain open() would make it (umask)."""
    import os
    import stat

    from graspy.io import write_atomic

    target = tmp_path / "out.json"
    write_atomic(target, "{}")
    mask = os.umask(0)
    os.umask(mask)
    assert stat.S_IMODE(target.stat().st_mode) == 0o666 & ~mask
