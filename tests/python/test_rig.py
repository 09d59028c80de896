# SPDX-License-Identifier: Apache-2.0
"""Rigs from Python (p4pcal.calibrate_rig, load_rig, triangulate): the same rig as `p4pcal
calibrate --camera`, its file read back, and what it measures."""
import pickle

import numpy as np
import pytest

import p4pcal
from conftest import SOURCE_DIR, TARGET_SPEC, run_cli, CHESSBOARD_EXIT

STEREO = SOURCE_DIR / "data" / "opencv-stereo-9x6"
CAMERAS = {"left": str(STEREO / "left*.jpg"), "right": str(STEREO / "right*.jpg")}


def test_the_rig_is_the_clis_and_reads_back(tmp_path):
    rig = p4pcal.calibrate_rig(TARGET_SPEC, CAMERAS)
    assert rig.names == ["left", "right"]
    run_cli("calibrate", "--quiet", "--target", TARGET_SPEC, "--camera", f"left={CAMERAS['left']}", "--camera",
            f"right={CAMERAS['right']}", "--output", tmp_path / "cli.yaml", expect=CHESSBOARD_EXIT)
    cli = p4pcal.load_rig(tmp_path / "cli.yaml")
    # The same inputs and the same solve: the same numbers but for rounding (the file's 16 digits, and
    # the solves' last bits, which another machine's vector code may order differently): 1e-9 of the
    # largest element, since a rounding error in one element is of the matrix's scale, not its own
    # (an element near zero differed by 4e-8 of itself, 5e-13 absolute, on the CI machine).
    r, t = rig.camera_from_reference("right")
    r_cli, t_cli = cli.camera_from_reference("right")
    np.testing.assert_allclose(t, t_cli, rtol=0, atol=1e-9)
    scale = np.abs(cli.covariance).max()
    np.testing.assert_allclose(rig.covariance, cli.covariance, rtol=0, atol=1e-9 * scale)
    assert rig.verdict_severity == "failure" and rig.verdict_headline.startswith("left: not usable yet")
    length, sigma = rig.baseline_mm("right")
    assert abs(length - np.linalg.norm(t)) < 1e-9 and 0 < sigma < 1
    assert rig.pose_covariance("right").shape == (6, 6)
    right = rig.camera("right")
    assert right.image_size == (640, 480) and right.intrinsics_covariance is not None
    rig.write(tmp_path / "py.yaml")
    again = p4pcal.load_rig(tmp_path / "py.yaml")
    np.testing.assert_array_equal(again.covariance, rig.covariance)
    with pytest.raises(ValueError, match="the rig has no camera 'middle'"):
        rig.camera("middle")
    # A pickled rig (multiprocessing, caches) is the same rig, its verdict's headline kept.
    back = pickle.loads(pickle.dumps(rig))
    np.testing.assert_array_equal(back.covariance, rig.covariance)
    assert back.names == rig.names and back.parameter_names == rig.parameter_names
    assert back.verdict_headline == rig.verdict_headline and back.verdict_severity == "failure"
    np.testing.assert_array_equal(back.camera_from_reference("right")[1], t)
    # Kalibr's and Basalt's files of it: Kalibr's radtan cannot hold opencv5's k3, Basalt no Brown-Conrady.
    with pytest.raises(ValueError, match="camera left: Kalibr's radtan model"):
        rig.write_kalibr(tmp_path / "chain.yaml")
    with pytest.raises(ValueError, match="camera left: Basalt has no Brown-Conrady"):
        rig.write_basalt(tmp_path / "basalt.json")
    assert not (tmp_path / "chain.yaml").exists()


def test_each_camera_its_own_model():
    # models= is --model NAME=M: the named camera's model, the others options' (opencv5 by default).
    rig = p4pcal.calibrate_rig(TARGET_SPEC, CAMERAS, models={"right": "opencv4"})
    assert "left.k3" in rig.parameter_names and "right.k3" not in rig.parameter_names
    assert "right.p2" in rig.parameter_names
    with pytest.raises(ValueError, match="models: no camera 'middle'"):
        p4pcal.calibrate_rig(TARGET_SPEC, CAMERAS, models={"middle": "kb4"})


def test_a_splined_camera_in_the_rig():
    # --model right=splined: its knots join the joint covariance; its rotation is not a result apart
    # from them (RigCalibration::RotationAbsorbedByLens).
    rig = p4pcal.calibrate_rig(TARGET_SPEC, CAMERAS, models={"right": "splined"})
    assert any(n.startswith("right.knot(") for n in rig.parameter_names)
    assert not any(n.startswith("left.knot(") for n in rig.parameter_names)
    assert rig.rotation_determined("right") is False and rig.rotation_determined("left") is True
    assert rig.camera("right").lens == "splined_stereographic"


def test_triangulate_splits_the_sigma(tmp_path):
    rig = p4pcal.calibrate_rig(TARGET_SPEC, CAMERAS)
    target = p4pcal.target(TARGET_SPEC)
    rows = []
    for camera in ("left", "right"):
        pixels = p4pcal.detect(STEREO / f"{camera}01.jpg", target)
        for i, (x, y) in enumerate(pixels):
            rows.append((f"c{i}", camera, float(x), float(y)))
    result = p4pcal.triangulate(rig, rows, lengths=[("c0", "c8")])
    assert result["position_mm"].shape == (54, 3)
    total = result["covariance"]
    np.testing.assert_allclose(total, result["calibration_covariance"] + result["observation_covariance"], rtol=1e-12, atol=1e-15)
    (length,) = result["lengths"]
    # The board's 200 mm row within 3 sigma (tests/cli/rig_test.cc says why).
    assert abs(length["length_mm"] - 200) < 3 * length["sigma_mm"]
    assert length["expanded_uncertainty_mm"] == pytest.approx(2 * length["sigma_mm"])
    with pytest.raises(ValueError, match="seen by 1 camera"):
        p4pcal.triangulate(rig, rows[:1] + [("lonely", "left", 10.0, 10.0)])


def test_rig_budget_before_it_is_built():
    # data/stereo_rig_design.yaml: f = 1000 px, B = 200 mm, 0.3 px; at 1 m on the axis the image noise's
    # depth sigma is the rectified pair's Z^2 sqrt(2) sigma / (f B).
    design = p4pcal.load_design(SOURCE_DIR / "data" / "stereo_rig_design.yaml")
    budget = p4pcal.rig_budget(design)
    np.testing.assert_allclose(budget["point_mm"][0], [0, 0, 1000])
    assert np.sqrt(budget["image_noise"][0, 2, 2]) == pytest.approx(1000**2 * np.sqrt(2) * 0.3 / (1000 * 200), rel=1e-9)
    np.testing.assert_allclose(budget["total"], budget["image_noise"] + budget["intrinsics"] + budget["extrinsics"],
                               rtol=1e-12, atol=1e-15)
    # Monte Carlo: 4000 trials' RMS has a relative standard error of 1 / sqrt(8000); three allowed.
    mc = p4pcal.rig_simulate(design, trials=4000, seed=3, threads=2)
    ratio = mc["rms_mm"] / mc["predicted_sigma_mm"]
    assert np.all(np.abs(ratio - 1) < 3 / np.sqrt(8000)), ratio
    # A calibrated rig's own covariance at the design's points.
    rig = p4pcal.calibrate_rig(TARGET_SPEC, CAMERAS)
    measured = p4pcal.rig_budget(design, rig=rig)
    assert measured["total"].shape == (3, 3, 3) and np.all(np.linalg.eigvalsh(measured["total"]) > 0)
    with pytest.raises(TypeError, match="rig: expected a p4pcal.Rig"):
        p4pcal.rig_budget(design, rig="rig.yaml")


SVG = "{http://www.w3.org/2000/svg}"


def test_rig_figures_are_svg_with_what_they_draw(tmp_path):
    # The rig's figures parsed as XML (not searched as text): the report's views each with one
    # ellipse (the right camera's; the reference has none), triangulate's depth plot with its three
    # curves and a dot per asked range on each, and diff's maps titled by both rigs' camera.
    import xml.etree.ElementTree as ET
    rig = tmp_path / "rig.yaml"
    run_cli("calibrate", "--quiet", "--target", TARGET_SPEC, "--camera", f"left={CAMERAS['left']}", "--camera",
            f"right={CAMERAS['right']}", "--output", rig, "--report", tmp_path / "report", expect=CHESSBOARD_EXIT)
    for view in ("rig_top.svg", "rig_side.svg"):
        root = ET.parse(tmp_path / "report" / view).getroot()
        assert len(root.findall(f"{SVG}polyline")) == 1, view
        assert "95 % ellipses x" in root.find(f"{SVG}text").text
    run_cli("triangulate", "--quiet", "--rig", rig, "--depths-mm", "500,1000", "--depth-plot", tmp_path / "depth.svg")
    root = ET.parse(tmp_path / "depth.svg").getroot()
    assert len(root.findall(f"{SVG}polyline")) == 3
    assert len(root.findall(f"{SVG}circle")) == 3 * 2
    assert sum(t.text == "range / 10: rays nearly parallel above" for t in root.iter(f"{SVG}text")) == 1
    run_cli("diff", "--quiet", rig, rig, "--svg", tmp_path / "diff.svg")
    titles = [t.text or "" for t in ET.parse(tmp_path / "diff.svg").getroot().iter(f"{SVG}text")]
    assert any(t.startswith("rig.yaml:right - rig.yaml:right") for t in titles), titles
