# SPDX-License-Identifier: Apache-2.0
"""Camera, target and version bindings against the files and the C++ tool."""
import re

import cv2
import numpy as np
import pytest

import p4pcal
from conftest import BINARY, CHESSBOARD, SOURCE_DIR, TARGET_SPEC, run_cli


def test_version_is_the_one_cmake_number():
    cmake = (SOURCE_DIR / "CMakeLists.txt").read_text()
    version = re.search(r"project\(p4pcal VERSION ([0-9.]+)", cmake).group(1)
    assert p4pcal.__version__ == version
    assert run_cli("--version")[1].strip() == f"p4pcal {version}"


def test_from_opencv_round_trips():
    K = np.array([[800.0, 0, 319.5], [0, 805.0, 239.5], [0, 0, 1]])
    dist = np.array([-0.2, 0.05, 0.001, -0.002, 0.01])
    camera = p4pcal.Camera.from_opencv(K, dist, (640, 480))
    np.testing.assert_array_equal(camera.K, K)
    np.testing.assert_array_equal(camera.dist, dist)
    assert camera.image_size == (640, 480)
    # Four coefficients are k1 k2 p1 p2 (k3 = 0); eight give the rational model back.
    four = p4pcal.Camera.from_opencv(K, dist[:4], (640, 480))
    np.testing.assert_array_equal(four.dist, np.r_[dist[:4], 0.0])
    eight = np.r_[dist, 0.1, 0.02, 0.003]
    np.testing.assert_array_equal(p4pcal.Camera.from_opencv(K, eight, (640, 480)).dist, eight)
    # Lists are taken as well as arrays.
    assert p4pcal.Camera.from_opencv(K.tolist(), list(dist), (640, 480)).image_size == (640, 480)


def test_from_opencv_fisheye_projects_as_cv2_fisheye():
    K = np.array([[227.438, 0, 471.412], [0, 226.608, 305.757], [0, 0, 1]])
    D = np.array([0.02538, -0.02553, 0.02230, -0.00797])
    camera = p4pcal.Camera.from_opencv_fisheye(K, D, (960, 600))
    assert camera.lens == "kannala_brandt"
    np.testing.assert_array_equal(camera.K, K)
    np.testing.assert_array_equal(camera.dist, D)
    # A board seen 60 deg off the axis: the pose from cv2.fisheye's own pixels is the truth
    # (noise-free: to the closed form's and refinement's rounding).
    board = p4pcal.target("checkerboard:9x6:24.23")
    obj = board.points_mm.reshape(-1, 1, 3)
    rvec, tvec = np.array([[0.2], [-0.9], [0.1]]), np.array([[300.0], [0.0], [250.0]])
    pixels, _ = cv2.fisheye.projectPoints(obj, rvec, tvec, K, D)
    pose = p4pcal.estimate_pose(camera, board, pixels.reshape(-1, 2))
    np.testing.assert_allclose(pose.translation_mm, tvec.ravel(), atol=1e-6)
    with pytest.raises(p4pcal.Error, match="^D: .*4 coefficients"):
        p4pcal.Camera.from_opencv_fisheye(K, D[:3], (960, 600))


def test_from_opencv_names_the_bad_argument():
    K = np.eye(3) * 500
    K[2, 2] = 1
    with pytest.raises(ValueError, match="^K: .*3 x 3.*shape \\(2, 3\\)"):
        p4pcal.Camera.from_opencv(K[:2], np.zeros(5), (640, 480))
    with pytest.raises(TypeError, match="^K: expected an array of real numbers"):
        p4pcal.Camera.from_opencv("not a matrix", np.zeros(5), (640, 480))
    skewed = K.copy()
    skewed[0, 1] = 1.0
    with pytest.raises(p4pcal.Error, match="^K: .*skew"):
        p4pcal.Camera.from_opencv(skewed, np.zeros(5), (640, 480))
    with pytest.raises(p4pcal.Error, match="^dist: .*got 3"):
        p4pcal.Camera.from_opencv(K, np.zeros(3), (640, 480))
    with pytest.raises(ValueError, match="^image_size: "):
        p4pcal.Camera.from_opencv(K, np.zeros(5), (0, 480))
    with pytest.raises(p4pcal.Error, match="fx -1 px: must be at least 1 px"):
        p4pcal.Camera.from_opencv(np.diag([-1.0, 1.0, 1.0]), np.zeros(5), (640, 480))


def test_load_camera_reads_what_opencv_reads():
    path = CHESSBOARD / "camera.yaml"
    camera = p4pcal.load_camera(str(path))
    fs = cv2.FileStorage(str(path), cv2.FILE_STORAGE_READ)
    np.testing.assert_array_equal(camera.K, fs.getNode("camera_matrix").mat())
    np.testing.assert_array_equal(camera.dist, fs.getNode("distortion_coefficients").mat().ravel())
    assert camera.image_size == (int(fs.getNode("image_width").real()), int(fs.getNode("image_height").real()))
    assert camera.intrinsics_covariance is None


def test_load_camera_errors_name_the_file(tmp_path):
    with pytest.raises(p4pcal.Error, match="missing.yaml"):
        p4pcal.load_camera(str(tmp_path / "missing.yaml"))
    bad = tmp_path / "bad.yaml"
    bad.write_text("%YAML:1.0\nimage_width: 640\n")
    with pytest.raises(p4pcal.Error, match="bad.yaml"):
        p4pcal.load_camera(str(bad))


def test_camera_save_is_read_back_by_opencv(tmp_path):
    K = np.array([[800.0, 0, 319.5], [0, 805.0, 239.5], [0, 0, 1]])
    camera = p4pcal.Camera.from_opencv(K, np.array([-0.2, 0.05, 0, 0, 0.01]), (640, 480))
    path = tmp_path / "camera.yaml"
    camera.save(str(path))
    fs = cv2.FileStorage(str(path), cv2.FILE_STORAGE_READ)
    np.testing.assert_array_equal(fs.getNode("camera_matrix").mat(), K)
    np.testing.assert_array_equal(p4pcal.load_camera(str(path)).dist, camera.dist)


def test_target_points_follow_the_spec():
    target = p4pcal.target(TARGET_SPEC)
    assert len(target) == 54 and target.type == "checkerboard" and target.spacing_mm == 25
    points = target.points_mm
    assert points.shape == (54, 3) and points.dtype == np.float64
    # OpenCV's order, row-major from the origin (target.h): point (row i, col j) at (25 j, 25 i, 0).
    i, j = np.divmod(np.arange(54), 9)
    np.testing.assert_array_equal(points, np.c_[25.0 * j, 25.0 * i, np.zeros(54)])
    square = p4pcal.target("square:450:40").points_mm
    np.testing.assert_array_equal(square[:, :2], [[-225, -225], [225, -225], [225, 225], [-225, 225]])


def test_bad_target_spec_is_an_error_naming_it():
    with pytest.raises(p4pcal.Error, match="checkerboard:9y6"):
        p4pcal.target("checkerboard:9y6:25")


def test_docstrings_carry_units():
    doc = p4pcal.estimate_pose.__doc__
    for words in ("px", "deg", "mm", "pixel_sigma", "estimator"):
        assert words in doc
    assert "px" in p4pcal.Camera.from_opencv.__doc__
    assert "mm" in p4pcal.budget.__doc__
