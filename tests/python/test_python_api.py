# SPDX-License-Identifier: Apache-2.0
"""Issue 22's Python half, each quoted failure a test: cv2's arrays and dtypes, images as numpy
arrays of uint8 or uint16 or as paths, None from a failed cv2.imread, exceptions that are also
ValueError / FileNotFoundError, bound results with __repr__ and to_dict, the calibration's
writers and residuals, NUL strings, Python-speaking messages, caps, Ctrl-C."""
import os
import pathlib
import signal
import subprocess
import sys
import textwrap
import time

import cv2
import numpy as np
import pytest

import p4pcal
from conftest import CHESSBOARD, SOURCE_DIR, TARGET_SPEC

CAMERA_FILE = str(CHESSBOARD / "camera.yaml")


@pytest.fixture(scope="module")
def gray(chessboard_images):
    return cv2.imread(chessboard_images[0], cv2.IMREAD_GRAYSCALE)


@pytest.fixture(scope="module")
def cv2_corners(gray):
    found, corners = cv2.findChessboardCorners(gray, (9, 6))
    assert found and corners.shape == (54, 1, 2) and corners.dtype == np.float32
    return corners


def test_cv2_corner_arrays_are_taken_as_they_come(camera, target, cv2_corners):
    # Issue 22: the (54, 1, 2) float32 array of cv2.findChessboardCorners was refused.
    flat = cv2_corners.reshape(-1, 2).astype(np.float64)
    reference = p4pcal.estimate_pose(camera, target, flat)
    wide = np.zeros((54, 4), np.float64)
    wide[:, 1:3] = flat
    for pixels in (cv2_corners, cv2_corners.reshape(1, 54, 2), wide[:, 1:3], np.asfortranarray(flat),
                   flat.astype(np.float32), flat.tolist()):
        pose = p4pcal.estimate_pose(camera, target, pixels)
        # float32 rounds a pixel to 2^-24 relative (~3e-5 px at 600 px); the attitude moves by
        # at most that over the lever of the board (~100 px): far below 1e-4 deg.
        np.testing.assert_allclose(pose.attitude_deg, reference.attitude_deg, atol=1e-4)
    with pytest.raises(TypeError, match="^pixels: .*complex"):
        p4pcal.estimate_pose(camera, target, flat.astype(np.complex128))
    with pytest.raises(TypeError, match="^pixels: .*real numbers"):
        p4pcal.estimate_pose(camera, target, np.array([["a", "b"]] * 54))
    with pytest.raises(ValueError, match=r"^pixels: .*\(n, 2\), \(n, 1, 2\) or \(1, n, 2\), got shape \(54, 2, 1\)"):
        p4pcal.estimate_pose(camera, target, flat.reshape(54, 2, 1))


def test_calibrate_takes_cv2_corners(target, chessboard_images):
    views = []
    for path in chessboard_images:
        found, corners = cv2.findChessboardCorners(cv2.imread(path, cv2.IMREAD_GRAYSCALE), (9, 6))
        views.append(corners if found else None)
    calibration = p4pcal.calibrate(target, views=views, image_size=(640, 480))
    assert calibration.rms_px < 1.0 and len(calibration.views) == len(chessboard_images)


def test_images_uint8_uint16_gray_bgr_and_paths_detect_alike(target, chessboard_images, gray):
    reference = p4pcal.detect(gray, target)
    bgr = cv2.imread(chessboard_images[0])
    assert gray.max() == 255  # so that uint16 scaled by its maximum maps back to the same bytes
    for image in (bgr, gray[:, :, None], gray.astype(np.uint16) * 257, cv2.cvtColor(bgr, cv2.COLOR_BGR2BGRA),
                  chessboard_images[0], pathlib.Path(chessboard_images[0])):
        np.testing.assert_allclose(p4pcal.detect(image, target), reference, atol=0.05)


def test_none_and_wrong_images_are_type_errors(target):
    # Issue 22: detect(None) after a failed cv2.imread raised pybind11's "incompatible function arguments".
    with pytest.raises(TypeError, match=r"^image is None \(did cv2.imread fail\?\)$"):
        p4pcal.detect(None, target)
    with pytest.raises(TypeError, match="^image: expected a uint8 or uint16 array, got dtype float64"):
        p4pcal.detect(np.zeros((480, 640)), target)
    with pytest.raises(ValueError, match=r"^image: .*got shape \(480, 640, 2\)"):
        p4pcal.detect(np.zeros((480, 640, 2), np.uint8), target)


def test_exceptions_are_also_the_standard_ones(camera, target, tmp_path):
    # Issue 22: a bad option value and a missing file raised p4pcal.Error (a RuntimeError) only.
    with pytest.raises(ValueError, match="estimator") as bad_option:
        p4pcal.estimate_pose(camera, target, np.zeros((54, 2)), estimator="foo")
    assert isinstance(bad_option.value, p4pcal.Error) and isinstance(bad_option.value, p4pcal.InvalidInputError)
    missing = str(tmp_path / "missing.yaml")
    for call in (lambda: p4pcal.load_camera(missing), lambda: p4pcal.load_design(missing),
                 lambda: p4pcal.detect(str(tmp_path / "missing.jpg"), target),
                 lambda: p4pcal.pose_images(camera, target, str(tmp_path / "missing.jpg"))):
        with pytest.raises(FileNotFoundError, match="missing") as error:
            call()
        assert isinstance(error.value, p4pcal.Error) and isinstance(error.value, p4pcal.MissingFileError)
    directory = tmp_path / "a_directory.yaml"
    directory.mkdir()
    with pytest.raises(OSError, match="a_directory.yaml") as error:
        p4pcal.load_camera(str(directory))
    assert isinstance(error.value, p4pcal.FileError) and not isinstance(error.value, FileNotFoundError)
    with pytest.raises(p4pcal.DetectionError) as not_found:
        p4pcal.detect(np.full((480, 640), 128, np.uint8), target)
    assert not_found.value.status == "not_found" and isinstance(not_found.value, p4pcal.Error)


def test_strings_with_a_nul_are_refused_not_cut(tmp_path):
    # Issue 22: load_camera('camera.yaml\0x') read camera.yaml; target('...\0junk') made a 9 x 6 board.
    with pytest.raises(ValueError, match="^path: contains a NUL character"):
        p4pcal.load_camera(CAMERA_FILE + "\0x")
    with pytest.raises(ValueError, match="^spec: contains a NUL character"):
        p4pcal.target("checkerboard:9x6:25\0junk")


def test_messages_speak_python(camera, target, chessboard_images):
    # Issue 22: pixel_sigma='auto' gave "Unable to cast Python instance"; outlier_sigma=inf said "must be >= 0".
    with pytest.raises(TypeError, match="^pixel_sigma: expected a positive number of px, or None .*got str 'auto'"):
        p4pcal.estimate_pose(camera, target, np.zeros((54, 2)), pixel_sigma="auto")
    with pytest.raises(ValueError, match="^outlier_sigma: expected a finite number >= 1 of sigmas, or 0 .*got inf"):
        p4pcal.calibrate(target, chessboard_images, outlier_sigma=float("inf"))
    with pytest.raises(ValueError, match="^threads: "):
        p4pcal.pose_images(camera, target, chessboard_images, threads=-1)


def test_results_have_repr_and_to_dict(camera, target, chessboard_images, gray):
    # Issue 22: Calibration and Design had no __repr__.
    pose = p4pcal.estimate_pose(camera, target, p4pcal.detect(gray, target))
    assert repr(pose).startswith("<p4pcal.Pose attitude_deg=(")
    assert pose.to_dict()["status"] == "ok" and pose.to_dict()["n_points"] == 54
    design = p4pcal.seed_design()
    assert repr(design).startswith("<p4pcal.Design ")
    row = p4pcal.budget(design)[0]
    assert repr(row).startswith("<p4pcal.BudgetRow estimator=") and row.to_dict()["unit"] == row.unit
    assert repr(camera).startswith("<p4pcal.Camera 640x480 ") and camera.to_dict()["image_size"] == (640, 480)
    calibration = p4pcal.calibrate(target, chessboard_images[:6])
    assert repr(calibration).startswith("<p4pcal.Calibration opencv5 640x480 ")
    assert repr(calibration.views[0]).startswith("<p4pcal.CalibrationView image=")
    assert repr(calibration.verdict[0]).startswith("<p4pcal.Finding ")
    assert calibration.to_dict()["views"][0] == calibration.views[0].to_dict()
    columns = p4pcal.columns(calibration.views)
    assert columns["rms_px"].dtype == np.float64 and columns["n_points"].dtype == np.int64


def test_a_spec_or_a_path_is_taken_where_a_target_or_camera_is(camera, target, gray):
    pixels = p4pcal.detect(gray, TARGET_SPEC)
    np.testing.assert_array_equal(pixels, p4pcal.detect(gray, target))
    by_name = p4pcal.estimate_pose(CAMERA_FILE, TARGET_SPEC, pixels)
    np.testing.assert_array_equal(by_name.attitude_deg, p4pcal.estimate_pose(camera, target, pixels).attitude_deg)
    assert len(p4pcal.Target(TARGET_SPEC)) == 54 and p4pcal.Camera(CAMERA_FILE).image_size == (640, 480)
    with pytest.raises(ValueError, match="checkerboard:9y6"):
        p4pcal.detect(gray, "checkerboard:9y6:25")
    with pytest.raises(TypeError, match="^target: expected a p4pcal.Target or a target spec"):
        p4pcal.detect(gray, 54)


def test_cameras_and_targets_pickle_for_workers(camera, target, chessboard_images, tmp_path):
    import pickle
    calibrated = p4pcal.calibrate(target, chessboard_images[:5]).camera
    for original in (camera, calibrated):
        copy = pickle.loads(pickle.dumps(original))
        # The OpenCV file's 17 significant digits: every double back to the bit.
        np.testing.assert_array_equal(copy.K, original.K)
        np.testing.assert_array_equal(copy.dist, original.dist)
        assert copy.intrinsics_names == original.intrinsics_names
        if original.intrinsics_covariance is not None:
            np.testing.assert_array_equal(copy.intrinsics_covariance, original.intrinsics_covariance)
    board = pickle.loads(pickle.dumps(target))
    np.testing.assert_array_equal(board.points_mm, target.points_mm)
    with pytest.raises(TypeError, match="a design's target cannot be pickled"):
        pickle.dumps(p4pcal.seed_design().target)


def test_calibration_writes_and_residuals(target, chessboard_images, tmp_path):
    # Issue 22: Python could not write the calibration report or get the residuals.
    calibration = p4pcal.calibrate(target, chessboard_images)
    calibration.write(tmp_path / "camera.yaml")
    again = p4pcal.load_camera(tmp_path / "camera.yaml")
    np.testing.assert_array_equal(again.K, calibration.camera.K)
    calibration.write_report(tmp_path / "report")
    assert (tmp_path / "report" / "report.html").stat().st_size > 1000
    residuals = calibration.residuals_px
    assert len(residuals) == len(chessboard_images) and residuals[0].shape == (54, 2)
    used = np.concatenate([r[np.isfinite(r[:, 0])] for r in residuals])
    # rms_px is sqrt(sum |r|^2 / N) over the points used: the residuals' own RMS.
    assert np.sqrt((used ** 2).sum(axis=1).mean()) == pytest.approx(calibration.rms_px, rel=1e-12)


def test_a_broadcast_giant_image_is_refused_before_any_copy(target):
    # Issue 22: a broadcast 70000 x 70000 array under a 3 GB address-space limit crashed with SIGSEGV.
    script = textwrap.dedent("""
        import resource, numpy as np
        resource.setrlimit(resource.RLIMIT_AS, (3 << 30, 3 << 30))
        import p4pcal
        t = p4pcal.target("checkerboard:9x6:25")
        try:
            p4pcal.detect(np.broadcast_to(np.uint8(7), (70000, 70000)), t)
        except ValueError as e:
            print("refused:", e)
    """)
    done = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, env=dict(os.environ))
    assert done.returncode == 0, done.stderr
    assert "refused: image: 70000 x 70000 px; at least 1 x 1 and at most 268435456 pixels" in done.stdout


INTERRUPTED = {
    "simulate": "p4pcal.simulate(p4pcal.seed_design(), trials=10**7, threads=2)",
    "pose_images": "p4pcal.pose_images(p4pcal.load_camera(CAMERA), p4pcal.target(SPEC), IMAGES * 400, threads=2)",
    "calibrate": "p4pcal.calibrate(p4pcal.target(SPEC), IMAGES * 400, threads=2)",
}


@pytest.mark.parametrize("call", sorted(INTERRUPTED))
def test_ctrl_c_stops_a_long_call_within_a_second(call, chessboard_images):
    # Issue 22: simulate with 10^7 trials ignored SIGINT for over 40 s. Each call here runs for
    # tens of seconds; SIGINT arrives 1.5 s in; the interpreter must end with KeyboardInterrupt
    # within a second of it (the watcher looks every 0.1 s; the library stops at its next image or
    # block of 65536 trials, well under a second on this machine).
    script = textwrap.dedent(f"""
        import sys, p4pcal
        CAMERA, SPEC, IMAGES = {CAMERA_FILE!r}, {TARGET_SPEC!r}, {chessboard_images!r}
        print("started", flush=True)
        try:
            {INTERRUPTED[call]}
        except KeyboardInterrupt:
            print("interrupted", flush=True)
            sys.exit(0)
        print("finished", flush=True)
    """)
    process = subprocess.Popen([sys.executable, "-c", script], stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                               text=True, env=dict(os.environ))
    assert process.stdout.readline().strip() == "started"
    time.sleep(1.5)
    sent = time.monotonic()
    process.send_signal(signal.SIGINT)
    out, err = process.communicate(timeout=60)
    took = time.monotonic() - sent
    assert out.strip() == "interrupted", (out, err)
    assert took < 1.0, f"{call} took {took:.2f} s to stop"
