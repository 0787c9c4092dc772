"""The 3-D view of the dual-arm X-ray scan (results/<name>/view.html) in a real browser:
Chromium headless (Debian package, installed by scripts/test.sh) loads the page offline, at t = 0
and mid-scan, and while playing. The page writes its status (JavaScript errors, the frame shown,
the world and screen positions of each arm's elbow, wrist and tool) into <pre id="view-status">,
read with --dump-dom; screenshots are checked pixel by pixel.

Independent references: the tool positions the page draws must equal the plant's recorded
`tool_p_world`, and the elbow and wrist positions Pinocchio's forward kinematics of the recorded
joint angles; then the screenshot must show each arm's colour where the page projects them."""

import csv
import html
import json
import os
import re
import shutil
import subprocess
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest
from PIL import Image

REPO = Path(__file__).resolve().parents[2]
WINDOW = (1280, 800)  # CSS px; the device scale factor is 1, so screenshot px = CSS px
# The 3-D canvas at a fixed size (top left of the page): --dump-dom and --screenshot give the
# page different viewport heights, so a size following the window would frame them differently.
CANVAS = (820, 640)
MID_SCAN_S = 0.72  # the orbit phase of dual_panda_xray runs over 0.401-1.040 s


def chromium_exe():
    exe = shutil.which("chromium") or shutil.which("chromium-browser")
    if exe is None:
        # scripts/test.sh installs it (apt) and sets REQUIRE_CHROMIUM when it could: then its
        # absence is a failure, never a skip.
        if os.environ.get("REQUIRE_CHROMIUM"):
            pytest.fail("chromium not found although scripts/test.sh installed it")
        pytest.skip("chromium is not installed and scripts/test.sh could not install it")
    return exe


@pytest.fixture(scope="module")
def scan(orchestrator_exe, fmu_dir, tmp_path_factory):
    """One run of the dual scan with its view (plots skipped: not what is tested here)."""
    out = tmp_path_factory.mktemp("dual_view")
    result = subprocess.run(
        [str(orchestrator_exe), "run", str(REPO / "examples" / "dual_panda_xray"), "--fmu-dir", str(fmu_dir),
         "--out", str(out), "--no-default-plots", "--quiet"],
        capture_output=True, text=True, timeout=300)
    assert result.returncode == 0, result.stderr
    assert f"view: {out / 'view.html'}" in result.stdout
    return out


def read_columns(path):
    with open(path, newline="") as f:
        rows = csv.reader(f)
        header = next(rows)
        data = list(rows)
    return {name: [row[i] for row in data] for i, name in enumerate(header)}


def browse(view, fragment, tmp_path, *, screenshot=None, budget_ms=4000):
    """Chromium headless on view.html#fragment; network resolution disabled (the page must be
    self-contained). Returns the page's status (from --dump-dom) or writes the screenshot."""
    args = [chromium_exe(), "--headless", "--no-sandbox", "--use-angle=swiftshader", "--enable-unsafe-swiftshader",
            "--hide-scrollbars", "--force-device-scale-factor=1", f"--window-size={WINDOW[0]},{WINDOW[1]}",
            "--host-resolver-rules=MAP * ~NOTFOUND", f"--user-data-dir={tmp_path / 'chromium-profile'}",
            f"--virtual-time-budget={budget_ms}"]
    args += [f"--screenshot={screenshot}"] if screenshot else ["--dump-dom"]
    result = subprocess.run(args + [f"file://{view}#{fragment}"], capture_output=True, text=True, timeout=120)
    assert result.returncode == 0, result.stderr[-3000:]
    if screenshot:
        assert Path(screenshot).is_file(), result.stderr[-3000:]
        return None
    found = re.search(r'<pre id="view-status">(.*?)</pre>', result.stdout, re.S)
    assert found, result.stdout[-2000:]
    status = json.loads(html.unescape(found.group(1)))
    assert status.get("errors") == [], status
    assert status.get("ready") is True, status
    return status


def pinocchio_points(view_input, robot, q):
    """World positions (m) of joint 4's and joint 6's frame origins (the view's elbow and wrist)
    of a shipped Panda at joint angles q, by Pinocchio from robots/panda.urdf."""
    assert robot["robot"] == "panda" and robot["urdf_path"] == ""
    model = pin.buildModelFromUrdf(str(REPO / "robots" / "panda.urdf"))
    data = model.createData()
    pin.forwardKinematics(model, data, np.array(q))
    base = pin.SE3(pin.rpy.rpyToMatrix(*robot["base_rpy_world_rad"]), np.array(robot["base_p_world_m"]))
    return {name: (base * data.oMi[model.getJointId(joint)]).translation
            for name, joint in (("elbow", "panda_joint4"), ("wrist", "panda_joint6"))}


def arm_colour(rgb):
    """'leader' (orange, red well above blue), 'follower' (blue, blue well above red) or None."""
    r, g, b = (int(c) for c in rgb[:3])
    if r - b > 60 and r > g:
        return "leader"
    if b - r > 60 and b > g:
        return "follower"
    return None


def check_frame(scan, tmp_path, t):
    view = scan / "view.html"
    fragment = f"t={t}&size={CANVAS[0]}x{CANVAS[1]}"
    status = browse(view, fragment, tmp_path)
    assert status["canvas"] == [0, 0, *CANVAS]
    shot = tmp_path / f"t{t}.png"
    browse(view, fragment, tmp_path, screenshot=shot)
    image = np.asarray(Image.open(shot).convert("RGB"))
    assert image.shape[:2] == (WINDOW[1], WINDOW[0])

    columns = read_columns(scan / "results.csv")
    times = np.array(columns["time"], dtype=float)
    row = int(np.argmin(np.abs(times - status["time_s"])))
    # The page shows the frame (60 per simulated s) nearest t, itself a recorded row (Float32 time).
    assert abs(status["time_s"] - t) <= 0.5 / 60 and abs(times[row] - status["time_s"]) < 1e-6
    view_input = json.loads((scan / "view-input.json").read_text())
    robots = {r["label"]: r for r in view_input["robots"]}
    assert set(robots) == {"leader", "follower"}
    points = {(p["robot"], p["name"]): p for p in status["points"]}
    for label, robot in robots.items():
        c = robot["component"]
        # Float32 on world coordinates of ~1 m: ~1e-7 m of rounding; 1e-5 m allows it with margin
        # and is still 100x below the 1 mm the scan is about.
        tool = np.array([float(columns[f"{c}.tool_p_world[{i}]"][row]) for i in (1, 2, 3)])
        assert np.abs(np.array(points[(label, "tool")]["world"]) - tool).max() < 1e-5, (label, t)
        q = [float(columns[f"{c}.q[{i}]"][row]) for i in range(1, 8)]
        for name, expected in pinocchio_points(view_input, robot, q).items():
            assert np.abs(np.array(points[(label, name)]["world"]) - expected).max() < 1e-5, (label, name, t)
            x, y = (int(round(v)) for v in points[(label, name)]["screen"])
            assert 0 <= x < CANVAS[0] and 0 <= y < CANVAS[1], (label, name, x, y)
            # The arm's colour covers its joint point (the capsule's axis passes through it): most of
            # a 7x7 patch around the projected point, so one anti-aliased pixel cannot decide.
            patch = image[max(y - 3, 0):y + 4, max(x - 3, 0):x + 4].reshape(-1, 3)
            share = np.mean([arm_colour(p) == label for p in patch])
            assert share > 0.6, f"{label} {name} at t={t}: px ({x}, {y}) {image[y, x]} share {share:.2f}"
    return status, image


def test_view_is_one_offline_file_of_reasonable_size(scan):
    text = (scan / "view.html").read_text()
    # Everything inline: no script or style loaded from elsewhere.
    assert not re.search(r"<script[^>]+src=|<link[^>]+href=", text)
    assert (scan / "view.html").stat().st_size < 5e6


def test_view_shows_the_arms_at_start_and_mid_scan(scan, tmp_path):
    _, start = check_frame(scan, tmp_path, 0)
    status, mid = check_frame(scan, tmp_path, MID_SCAN_S)
    # Not blank: in the 3-D canvas, plenty of pixels unlike the background (the arms, table,
    # patient, pedestals: ~20 %), both arms' colours among them (each arm covers ~3 % of it).
    scene = (slice(0, CANVAS[1]), slice(0, CANVAS[0]))
    background = start[5, 5]
    for image in (start, mid):
        canvas = image[scene].astype(int)
        assert np.mean(np.any(np.abs(canvas - background) > 30, axis=2)) > 0.10
        colours = [arm_colour(p) for p in canvas[::4, ::4].reshape(-1, 3)]
        share = {label: colours.count(label) / len(colours) for label in ("leader", "follower")}
        assert min(share.values()) > 0.01, share
    # The arms moved between the frames: the two screenshots of the canvas differ.
    assert np.mean(np.any(start[scene] != mid[scene], axis=2)) > 0.01
    assert 0 < status["frame"] < status["frame_count"] - 1


def test_playing_reaches_the_last_frame(scan, tmp_path):
    # 1.44 s of scan at 4x: 0.36 s of (virtual) time; the budget leaves ample margin.
    status = browse(scan / "view.html", "play&speed=4", tmp_path, budget_ms=6000)
    assert status["played_to_end"] is True
    assert status["frame"] == status["frame_count"] - 1
    assert status["playing"] is False


def test_view_subcommand_rewrites_the_same_page_from_the_results_folder(scan, orchestrator_exe, tmp_path):
    copy = tmp_path / "copy"
    copy.mkdir()
    for name in ("results.csv", "view-input.json"):
        shutil.copy(scan / name, copy / name)
    result = subprocess.run([str(orchestrator_exe), "view", str(copy)], capture_output=True, text=True)
    assert result.returncode == 0, result.stderr
    assert (copy / "view.html").read_bytes() == (scan / "view.html").read_bytes()
    (copy / "view-input.json").unlink()
    result = subprocess.run([str(orchestrator_exe), "view", str(copy)], capture_output=True, text=True)
    assert result.returncode == 3 and "view-input.json" in result.stderr


def test_no_view_writes_neither_file(orchestrator_exe, fmu_dir, tmp_path):
    out = tmp_path / "out"
    result = subprocess.run(
        [str(orchestrator_exe), "run", str(REPO / "examples" / "dual_panda_xray"), "--fmu-dir", str(fmu_dir),
         "--out", str(out), "--no-default-plots", "--quiet", "--no-view", "--stop", "0.05"],
        capture_output=True, text=True, timeout=300)
    assert result.returncode == 0, result.stderr
    assert (out / "results.csv").is_file()
    assert not (out / "view.html").exists() and not (out / "view-input.json").exists()
    assert "view:" not in result.stdout
