# SPDX-License-Identifier: Apache-2.0
"""mrcal as the oracle of p4pcal's .cameramodel files (Debian's python3-mrcal, which
scripts/install-deps.sh installs; skipped where it is not installed): a file p4pcal writes, read by
mrcal.cameramodel, projects as p4pcal projects; a file mrcal writes, read by p4pcal, projects as
mrcal.project does. Both to 1e-6 px over the image: the files carry 17 significant digits (p4pcal)
and mrcal's 10 (mrcal's own writer, whose rounding is then the same on both sides)."""
import numpy as np
import pytest

import p4pcal
from conftest import CHESSBOARD, CHESSBOARD_EXIT, TARGET_SPEC, run_cli

mrcal = pytest.importorskip("mrcal")


def points_over_the_image(camera, n=400, seed=31):
    """Camera-frame points whose pixels cover the image (unprojected by OpenCV's model through p4pcal's
    own projection would be circular: random directions within the field instead), 0.5 .. 5 m away."""
    rng = np.random.default_rng(seed)
    (w, h), k = camera.image_size, camera.K
    x = (rng.uniform(0, w, n) - k[0, 2]) / k[0, 0]
    y = (rng.uniform(0, h, n) - k[1, 2]) / k[1, 1]
    z = rng.uniform(500, 5000, n)
    return np.stack([x * z, y * z, z], axis=1)


@pytest.mark.parametrize("model", ["pinhole", "opencv4", "opencv5", "opencv8"])
def test_a_model_p4pcal_writes_projects_the_same_in_mrcal(tmp_path, model):
    out = tmp_path / "camera.cameramodel"
    run_cli("calibrate", "--target", TARGET_SPEC, "--images", CHESSBOARD, "--model", model, "--quiet",
            "--output", tmp_path / "camera.yaml", "--mrcal", out, expect=CHESSBOARD_EXIT)  # every model misses the set
    mine = p4pcal.load_camera(tmp_path / "camera.yaml")
    theirs = mrcal.cameramodel(str(out))
    assert theirs.imagersize().tolist() == list(mine.image_size)
    assert theirs.intrinsics()[0] == {"pinhole": "LENSMODEL_PINHOLE"}.get(model, "LENSMODEL_" + model.upper())
    points = points_over_the_image(mine)
    np.testing.assert_allclose(mrcal.project(points, *theirs.intrinsics()), mine.project(points), rtol=0, atol=1e-6)
    # And p4pcal reads its own .cameramodel to the same camera.
    back = p4pcal.load_camera(out)
    np.testing.assert_array_equal(back.K, mine.K)
    np.testing.assert_array_equal(back.dist[:len(mine.dist)], mine.dist)


@pytest.mark.parametrize("lensmodel,distortion", [
    ("LENSMODEL_PINHOLE", []),
    ("LENSMODEL_OPENCV4", [-0.27, 0.09, 0.0012, -0.0008]),
    ("LENSMODEL_OPENCV5", [-0.27, 0.09, 0.0012, -0.0008, -0.02]),
    ("LENSMODEL_OPENCV8", [0.61, -0.12, 0.0012, -0.0008, 0.003, 0.88, 0.05, -0.002]),
])
def test_a_model_mrcal_writes_projects_the_same_in_p4pcal(tmp_path, lensmodel, distortion):
    intrinsics = np.array([1402.5, 1399.25, 958.125, 603.5] + distortion)
    model = mrcal.cameramodel(intrinsics=(lensmodel, intrinsics), imagersize=(1920, 1200),
                              extrinsics_rt_fromref=np.array([0.01, -0.02, 0.03, 100.0, -20.0, 5.0]))
    path = tmp_path / "theirs.cameramodel"
    model.write(str(path), note="written by mrcal for p4pcal's test")
    mine = p4pcal.load_camera(path)
    assert mine.image_size == (1920, 1200)
    points = points_over_the_image(mine)
    np.testing.assert_allclose(mine.project(points), mrcal.project(points, *mrcal.cameramodel(str(path)).intrinsics()),
                               rtol=0, atol=1e-6)


def test_diff_across_the_tools(tmp_path):
    """p4pcal diff of its calibration against the same camera as an mrcal file: the mrcal side has no
    covariance, so p4pcal's uncertainty alone judges, and the two agree (the same numbers)."""
    yaml, cameramodel = tmp_path / "mine.yaml", tmp_path / "theirs.cameramodel"
    run_cli("calibrate", "--target", TARGET_SPEC, "--images", CHESSBOARD, "--quiet", "--output", yaml,
            "--mrcal", cameramodel, expect=CHESSBOARD_EXIT)
    code, out, err = run_cli("diff", yaml, cameramodel, "--range", "300")
    assert code == 0, err
    assert "consistent" in out and "theirs.cameramodel" in out, out


def test_a_splined_calibration_p4pcal_writes_projects_the_same_in_mrcal(tmp_path):
    """--model splined on the real set: mrcal reads the .cameramodel (its name, whole degrees of field,
    and 4 + 2 Nx Ny intrinsics) and projects as p4pcal's own file does; p4pcal reads both back alike."""
    yaml, cameramodel = tmp_path / "camera.yaml", tmp_path / "camera.cameramodel"
    code, out, err = run_cli("calibrate", "--target", TARGET_SPEC, "--images", CHESSBOARD, "--model", "splined",
                             "--output", yaml, "--mrcal", cameramodel, check=False)
    assert code in (0, CHESSBOARD_EXIT), err
    assert "splined grid LENSMODEL_SPLINED_STEREOGRAPHIC_order=3_Nx=7_Ny=6_fov_x_deg=" in out, out
    theirs = mrcal.cameramodel(str(cameramodel))
    assert theirs.intrinsics()[0].startswith("LENSMODEL_SPLINED_STEREOGRAPHIC_order=3_Nx=7_Ny=6_")
    mine = p4pcal.load_camera(yaml)
    points = points_over_the_image(mine)
    np.testing.assert_allclose(mrcal.project(points, *theirs.intrinsics()), mine.project(points), rtol=0, atol=1e-6)
    back = p4pcal.load_camera(cameramodel)
    np.testing.assert_allclose(back.project(points), mine.project(points), rtol=0, atol=1e-9)


def test_a_splined_model_mrcal_writes_projects_the_same_in_p4pcal(tmp_path):
    rng = np.random.default_rng(7)
    lensmodel = "LENSMODEL_SPLINED_STEREOGRAPHIC_order=3_Nx=16_Ny=12_fov_x_deg=120"
    intrinsics = np.concatenate([[1402.5, 1399.25, 958.125, 603.5], rng.normal(0, 0.01, 2 * 16 * 12)])
    path = tmp_path / "theirs.cameramodel"
    mrcal.cameramodel(intrinsics=(lensmodel, intrinsics), imagersize=(1920, 1200)).write(str(path))
    mine = p4pcal.load_camera(path)
    points = points_over_the_image(mine)
    np.testing.assert_allclose(mine.project(points), mrcal.project(points, *mrcal.cameramodel(str(path)).intrinsics()),
                               rtol=0, atol=1e-6)


def test_the_splined_fit_against_mrcal_calibrate_cameras(tmp_path):
    """mrcal-calibrate-cameras (Debian's mrcal 2.2) on p4pcal's corners of the real set, the same splined
    spec, board warp, no outlier rejection; mrcal holds its core too (its optimization_inputs say
    do_optimize_intrinsics_core False), at its own stereographic fit, where p4pcal holds opencv8's.
    Measured: p4pcal's pixel RMS 1.4 % below mrcal's (0.1524 against 0.1546 px per point), the warps
    within one of p4pcal's sigmas, the projection uncertainties 5 % apart at the centre and 15 % at (550, 130)."""
    import shutil
    import subprocess
    if shutil.which("mrcal-calibrate-cameras") is None:
        pytest.skip("mrcal-calibrate-cameras is not installed: scripts/install-deps.sh installs mrcal")
    spec = "splined:3:7:6:82"
    corners = tmp_path / "corners.vnl"
    run_cli("calibrate", "--target", TARGET_SPEC, "--images", CHESSBOARD, "--quiet", "--output", tmp_path / "c.yaml",
            "--save-corners", corners, expect=CHESSBOARD_EXIT)
    done = subprocess.run(["mrcal-calibrate-cameras", "--corners-cache", str(corners), "--lensmodel",
                           "LENSMODEL_SPLINED_STEREOGRAPHIC_order=3_Nx=7_Ny=6_fov_x_deg=82", "--focal", "530",
                           "--object-spacing", "25", "--object-width-n", "9", "--object-height-n", "6",
                           "--imagersize", "640", "480", "--skip-outlier-rejection", "--outdir", str(tmp_path),
                           str(CHESSBOARD / "left*.jpg")], capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    theirs = mrcal.cameramodel(str(tmp_path / "camera-0.cameramodel"))
    inputs = theirs.optimization_inputs()
    assert not inputs["do_optimize_intrinsics_core"]
    # mrcal's printed RMS counts its regularisation terms among the measurements: the pixels' alone.
    x = mrcal.optimizer_callback(**inputs, no_jacobian=True)[1]
    pixel = x[:mrcal.num_measurements_boards(**inputs)]
    mrcal_rms_px = np.sqrt(2 * np.mean(pixel ** 2))  # per point, as p4pcal's
    ours = p4pcal.calibrate(TARGET_SPEC, corners=corners, image_size=(640, 480), model=spec, board_warp=True)
    print(f"RMS p4pcal {ours.rms_px:.4f} px, mrcal {mrcal_rms_px:.4f} px")
    # Both hold a core and fit the same knots: neither should fit worse than the other by 1 %.
    assert ours.rms_px < 1.01 * mrcal_rms_px
    warp, warp_sigma = np.array(ours.board_warp_mm), np.sqrt(np.diag(ours.board_warp_covariance))
    np.testing.assert_array_less(np.abs(warp - inputs["calobject_warp"]), 3 * warp_sigma)
    # The projection uncertainty at the map's range, at the cell nearest the centre and at one the views
    # reach in the top-right (the splined model's own map; mrcal's worst direction at the same point).
    grid = ours.projection_uncertainty[0]
    sigma = grid["sigma_px"].reshape(-1)
    for target_px in [(320, 240), (540, 120)]:
        cell = int(np.argmin(np.linalg.norm(grid["pixels_px"] - np.array(target_px), axis=1)))
        v = mrcal.unproject(np.ascontiguousarray(grid["pixels_px"][cell], dtype=float), *theirs.intrinsics(), normalize=True)
        theirs_sigma = mrcal.projection_uncertainty(v * grid["range_mm"], theirs, what="worstdirection-stdev")
        print(f"at {grid['pixels_px'][cell]}: p4pcal {sigma[cell]:.4f} px, mrcal {float(theirs_sigma):.4f} px")
        assert abs(sigma[cell] - theirs_sigma) < 0.2 * theirs_sigma


def test_a_splined_calibration_keeps_its_grid_and_start_through_pickle(target, chessboard_images):
    """A splined calibration from Python: the grid given and the lean start named (the CLI's --spline-start),
    pickled as what made it and calibrated again to the same knots (a grid dropped on the way would
    silently give the default rule's)."""
    import pickle
    calibration = p4pcal.calibrate(target, chessboard_images, model="splined:3:6:5:84", spline_start="opencv5")
    assert calibration.model == "splined" and calibration.camera.lens == "splined_stereographic"
    assert calibration.camera.to_dict()["splined_model"] == "LENSMODEL_SPLINED_STEREOGRAPHIC_order=3_Nx=6_Ny=5_fov_x_deg=84"
    with pytest.raises(ValueError, match="no OpenCV coefficients"):
        calibration.camera.dist
    back = pickle.loads(pickle.dumps(calibration))
    assert back.camera.to_dict()["splined_model"] == calibration.camera.to_dict()["splined_model"]
    assert back.rms_px == calibration.rms_px
    points = points_over_the_image(calibration.camera)
    np.testing.assert_array_equal(back.camera.project(points), calibration.camera.project(points))
    with pytest.raises(ValueError, match="spline start: must be a lean model"):
        p4pcal.calibrate(target, chessboard_images, model="splined", spline_start="splined")
