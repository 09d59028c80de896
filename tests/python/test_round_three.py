# SPDX-License-Identifier: Apache-2.0
"""Issue 30's Python cases, each a quoted failure: instances whose C++ object was never made,
diff's verdict when it cannot judge and its paths, a Target from a file pickled as what was
parsed, and Ctrl-C in diff."""
import pickle

import numpy as np
import pytest

import p4pcal
from conftest import CHESSBOARD, SOURCE_DIR, TARGET_SPEC

CAMERA_FILE = str(CHESSBOARD / "camera.yaml")


@pytest.mark.parametrize("use", [
    lambda t: t.points_mm,
    lambda t: len(t),
    lambda t: t.to_dict(),
    lambda t: pickle.dumps(t),
])
def test_a_target_never_initialised_is_a_type_error(use):
    # Issue 30: pickle's NEWOBJ without state made a Target whose points were garbage (or SIGSEGV).
    half = pickle.loads(b"\x80\x02cp4pcal._p4pcal\nTarget\n)\x81.")
    with pytest.raises(TypeError, match="never initialised"):
        use(half)


def test_every_class_refuses_an_instance_never_initialised(camera):
    # Camera.__new__(Camera).__getstate__() and estimate_pose(Camera.__new__(Camera), ...) crashed.
    cam = p4pcal.Camera.__new__(p4pcal.Camera)
    with pytest.raises(TypeError, match="p4pcal.Camera: this instance was never initialised"):
        cam.__getstate__()
    with pytest.raises(TypeError, match="never initialised"):
        p4pcal.estimate_pose(cam, TARGET_SPEC, np.zeros((54, 2)))
    for cls in (p4pcal.Design, p4pcal.Pose, p4pcal.Calibration, p4pcal.Target):
        half = cls.__new__(cls)
        with pytest.raises(TypeError, match="never initialised"):
            repr(half)
    # A __setstate__ that raises leaves nothing usable behind.
    board = p4pcal.Target.__new__(p4pcal.Target)
    with pytest.raises(Exception):
        board.__setstate__(("no such target", ""))
    with pytest.raises(TypeError, match="never initialised"):
        board.points_mm


def test_diff_cannot_judge_without_covariance_and_takes_paths(camera, tmp_path):
    # Issue 30: diff returned consistent: True for a file without covariance, and diff(path, path)
    # was pybind11's "incompatible function arguments".
    plain = tmp_path / "plain.yaml"
    p4pcal.Camera.from_opencv(camera.K, camera.dist, camera.image_size).save(plain)
    d = p4pcal.diff(str(plain), str(plain))
    assert d["consistent"] is None
    assert d["with_uncertainty"] is False
    assert "the significance is unknown" in d["summary"]
    circles = str(SOURCE_DIR / "data" / "circles-asym-4x11-left" / "camera.yaml")  # p4pcal's, with its covariance
    calibrated = p4pcal.diff(circles, circles)
    assert calibrated["consistent"] is True
    with pytest.raises(ValueError, match=r"grid: expected \(cols, rows\), whole numbers of cells from 2 to 1000"):
        p4pcal.diff(CAMERA_FILE, CAMERA_FILE, grid=(1, 1))


def test_a_target_file_pickles_as_what_was_parsed(tmp_path, monkeypatch):
    # Issue 30: a Target from a file pickled as its path; a worker in another folder (or after the
    # file changed) got another target, silently.
    (tmp_path / "board.yaml").write_text(
        "target_type: checkerboard\ntargetCols: 6\ntargetRows: 4\nrowSpacingMeters: 0.03\ncolSpacingMeters: 0.03\n")
    monkeypatch.chdir(tmp_path)
    board = p4pcal.Target("board.yaml")
    state = pickle.dumps(board)
    (tmp_path / "board.yaml").write_text(
        "target_type: checkerboard\ntargetCols: 9\ntargetRows: 6\nrowSpacingMeters: 0.025\ncolSpacingMeters: 0.025\n")
    elsewhere = tmp_path / "elsewhere"
    elsewhere.mkdir()
    monkeypatch.chdir(elsewhere)
    back = pickle.loads(state)
    assert len(back) == 24
    np.testing.assert_array_equal(back.points_mm, board.points_mm)


def test_a_pixel_that_is_not_finite_is_refused(camera, target):
    # Issue 30: estimate_pose with an inf pixel dropped the point silently (the CLI refuses it).
    pixels = p4pcal.detect(str(CHESSBOARD / "left01.jpg"), target)
    pixels[7, 0] = np.inf
    with pytest.raises(ValueError, match=r"pixels\[7\]: \(inf, .*\) is not a pixel"):
        p4pcal.estimate_pose(camera, target, pixels)
    pixels[7] = np.nan  # a point not seen: the pose of the others
    assert p4pcal.estimate_pose(camera, target, pixels).ok


def test_calibration_views_carry_cv2s_rvec_and_tvec(target, chessboard_images):
    # Issue 30: CalibrationView had no rvec/tvec; cv2.projectPoints with them gives the
    # calibration's own projections (observation + residual), to its printed precision.
    import cv2
    calibration = p4pcal.calibrate(target, chessboard_images[:6])
    camera = calibration.camera
    object_points = target.points_mm.astype(np.float64)
    for view, observed, residual in zip(calibration.views, calibration.points_px, calibration.residuals_px):
        assert view.rvec.shape == (3, 1) and view.tvec.shape == (3, 1)
        projected, _ = cv2.projectPoints(object_points, view.rvec, view.tvec, camera.K, camera.dist)
        np.testing.assert_allclose(projected.reshape(-1, 2), observed + residual, atol=1e-6)
    # The camera's standard deviations beside K and dist, in intrinsics_names order.
    sd = calibration.camera.intrinsics_std_dev
    assert sd.shape == (len(calibration.camera.intrinsics_names),)
    np.testing.assert_allclose(sd ** 2, np.diag(calibration.camera.intrinsics_covariance))


def test_arrays_given_as_images_say_where_they_go(target, chessboard_images):
    # Issue 30: calibrate(target, [ndarray, ...]) was "expected a str".
    pixels = p4pcal.detect(chessboard_images[0], target)
    with pytest.raises(TypeError, match=r"images\[0\]: a pixel array: pass the views' pixels as views="):
        p4pcal.calibrate(target, [pixels, pixels, pixels])
    import cv2
    image = cv2.imread(chessboard_images[0])
    with pytest.raises(TypeError, match=r"images\[0\]: an image array: images are paths"):
        p4pcal.calibrate(target, [image])


def test_out_of_range_integers_say_their_range(target, chessboard_images):
    # Issue 30: an int out of a C++ int's range got pybind11's "incompatible function arguments".
    with pytest.raises(ValueError, match="threads: expected a whole number from 0 to 256, got 100000000000000000000"):
        p4pcal.pose_images(CAMERA_FILE, target, chessboard_images[:1], threads=10 ** 20)
    with pytest.raises(ValueError, match="trials: expected a whole number from 2 to 100000000, got -5"):
        p4pcal.simulate(p4pcal.seed_design(), trials=-5)
    with pytest.raises(TypeError, match="seed: expected a whole number from 0 to .*, got float 1.5"):
        p4pcal.simulate(p4pcal.seed_design(), trials=10, seed=1.5)
    assert len(p4pcal.simulate(p4pcal.seed_design(), trials=10, seed=np.int64(3), threads=np.int32(1))) > 0


def test_a_calibration_pickles(target, chessboard_images, tmp_path):
    # Issue 30: a Calibration could not be pickled ("cannot pickle 'p4pcal._p4pcal.Calibration'"),
    # so that Dask and multiprocessing could not return one from a worker. It pickles as what made
    # it and unpickles by calibrating again: the same numbers to the last bit, in another folder.
    calibration = p4pcal.calibrate(target, chessboard_images[:6], model="opencv4", board_warp=True,
                                   outlier_sigma=3, max_uncertainty_px=0.5)
    data = pickle.dumps(calibration)
    back = pickle.loads(data)
    np.testing.assert_array_equal(back.intrinsics, calibration.intrinsics)
    np.testing.assert_array_equal(back.intrinsics_covariance, calibration.intrinsics_covariance)
    np.testing.assert_array_equal(back.board_warp_mm, calibration.board_warp_mm)
    assert back.model == "opencv4" and back.rms_px == calibration.rms_px
    assert back.verdict_headline == calibration.verdict_headline
    assert [v.image for v in back.views] == [v.image for v in calibration.views]
    for a, b in zip(back.residuals_px, calibration.residuals_px):
        np.testing.assert_array_equal(a, b)
    # A target file's calibration unpickles with the file gone.
    spec = tmp_path / "board.yaml"
    spec.write_text("target:\n  type: checkerboard\n  cols: 9\n  rows: 6\n  pitch_mm: 25\n")
    from_file = p4pcal.calibrate(str(spec), views=[v for v in calibration.points_px], image_size=(640, 480))
    data = pickle.dumps(from_file)
    spec.unlink()
    np.testing.assert_array_equal(pickle.loads(data).intrinsics, from_file.intrinsics)
    # A state that is not a Calibration's is a TypeError naming what it should hold.
    half = p4pcal.Calibration.__new__(p4pcal.Calibration)
    with pytest.raises(TypeError, match="not a pickled p4pcal Calibration of this version"):
        half.__setstate__((99,))
