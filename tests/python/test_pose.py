# SPDX-License-Identifier: Apache-2.0
"""estimate_pose, detect and pose_images against the C++ tool on the real chessboard set, against
cv2.solvePnP on the same pixels, and their error mapping, shapes and GIL."""
import threading
import time

import cv2
import numpy as np
import pytest

import p4pcal
from conftest import CHESSBOARD, TARGET_SPEC, assert_rows_equal, read_csv, run_cli

CAMERA = str(CHESSBOARD / "camera.yaml")


@pytest.fixture(scope="module")
def cli_poses(tmp_path_factory, chessboard_images):
    csv_path = tmp_path_factory.mktemp("pose") / "poses.csv"
    run_cli("pose", "--camera", CAMERA, "--target", TARGET_SPEC, "--csv", csv_path, *chessboard_images)
    return read_csv(csv_path)


def test_pose_images_rows_are_the_tools_csv(camera, target, chessboard_images, cli_poses):
    header, cli_rows = cli_poses
    rows = p4pcal.pose_images(camera, target, chessboard_images, threads=2)
    assert_rows_equal(rows, header, cli_rows)


def test_pose_images_takes_a_directory_and_threads_change_nothing(camera, target, chessboard_images):
    one = p4pcal.pose_images(camera, target, str(CHESSBOARD), threads=1)
    two = p4pcal.pose_images(camera, target, [str(CHESSBOARD)], threads=2)
    assert [r.image for r in one] == chessboard_images
    assert [r.to_dict() for r in one] == [r.to_dict() for r in two]


def test_pandas_takes_the_rows_with_the_csv_columns(camera, target, chessboard_images, cli_poses):
    pandas = pytest.importorskip("pandas")
    frame = pandas.DataFrame(p4pcal.pose_images(camera, target, chessboard_images[:3], as_columns=True))
    assert list(frame.columns) == cli_poses[0]
    assert frame["n_points"].dtype.kind == "i" and frame["ambiguous"].dtype == bool


def test_estimate_pose_on_detected_pixels_is_the_tools_pose(camera, target, chessboard_images, cli_poses):
    _, cli_rows = cli_poses
    for path, cli in zip(chessboard_images, cli_rows):
        pixels = p4pcal.detect(cv2.imread(path, cv2.IMREAD_GRAYSCALE), target)
        assert pixels.shape == (54, 2) and pixels.dtype == np.float64
        pose = p4pcal.estimate_pose(camera, target, pixels)
        # The same pixels through the same code: equal to the CSV's shortest round-trip digits.
        # cv2.imread and p4pcal's libjpeg decode are the same libjpeg-turbo; 1e-9 allows for a
        # last-bit difference in the decoded image's corner refinement.
        expected = [float(cli[k]) for k in ("azimuth_deg", "pitch_deg", "roll_deg")]
        np.testing.assert_allclose(pose.attitude_deg, expected, rtol=0, atol=1e-9)
        np.testing.assert_allclose(pose.translation_mm, [float(cli[k]) for k in ("tx_mm", "ty_mm", "tz_mm")],
                                   rtol=0, atol=1e-9)
        sigma = [float(cli["sigma_" + k]) for k in ("azimuth_deg", "pitch_deg", "roll_deg", "tx_mm", "ty_mm", "tz_mm")]
        np.testing.assert_allclose(pose.sigma, sigma, rtol=1e-9)
        np.testing.assert_allclose(pose.rvec, [float(cli[k]) for k in ("rvec_x", "rvec_y", "rvec_z")], atol=1e-12)
        assert pose.rms_px == pytest.approx(float(cli["rms_px"]), rel=1e-9)
        assert pose.ambiguous == (cli["ambiguous"] == "true")


def test_estimate_pose_agrees_with_solvepnp(camera, target, chessboard_images):
    # Both minimise the same reprojection error through the same distortion model: their optima
    # differ by the solvers' stopping rules only. 1e-3 sigma is far below anything the data can
    # tell apart and far above double rounding; a wrong frame, sign or unit is many sigma.
    for path in chessboard_images:
        pixels = p4pcal.detect(cv2.imread(path), target)  # BGR, as cv2.imread gives
        pose = p4pcal.estimate_pose(camera, target, pixels)
        ok, rvec, tvec = cv2.solvePnP(target.points_mm, pixels, camera.K, camera.dist, flags=cv2.SOLVEPNP_ITERATIVE)
        assert ok
        ok, rvec, tvec = cv2.solvePnP(target.points_mm, pixels, camera.K, camera.dist, rvec, tvec,
                                      useExtrinsicGuess=True, flags=cv2.SOLVEPNP_ITERATIVE)
        sigma_t = pose.sigma[3:]
        assert np.all(np.abs(tvec.ravel() - pose.translation_mm) < 1e-3 * sigma_t), path
        # rvec difference as an angle, against the smallest attitude sigma (deg -> rad).
        delta = cv2.Rodrigues(cv2.Rodrigues(rvec)[0].T @ pose.rotation)[0]
        assert np.linalg.norm(delta) < 1e-3 * np.radians(pose.sigma[:3].min()), path


def test_covariance_is_symmetric_with_sigma_its_diagonal(camera, target, chessboard_images):
    pixels = p4pcal.detect(cv2.imread(chessboard_images[0]), target)
    pose = p4pcal.estimate_pose(camera, target, pixels, pixel_sigma=0.25)
    assert pose.covariance.shape == (6, 6)
    # A C A^T in floating point: symmetric to rounding.
    np.testing.assert_allclose(pose.covariance, pose.covariance.T, rtol=1e-12, atol=0)
    np.testing.assert_allclose(pose.sigma, np.sqrt(np.diag(pose.covariance)), rtol=1e-15)
    assert pose.pixel_sigma_px == 0.25 and "estimated" not in pose.message
    # A covariance scales with sigma^2: at 0.5 px four times that at 0.25 px.
    doubled = p4pcal.estimate_pose(camera, target, pixels, pixel_sigma=0.5)
    np.testing.assert_allclose(doubled.covariance, 4 * pose.covariance, rtol=1e-12)
    assert pose.covariance_intrinsics is None  # the camera file has no covariance


@pytest.mark.parametrize("estimator", ["paper", "closed_form", "refined"])
def test_every_estimator_is_reachable(camera, target, chessboard_images, estimator):
    pixels = p4pcal.detect(cv2.imread(chessboard_images[0]), target)
    pose = p4pcal.estimate_pose(camera, target, pixels, estimator=estimator)
    assert pose.estimator == estimator
    refined = p4pcal.estimate_pose(camera, target, pixels)
    # The closed forms are within a few of their sigma of the refined optimum on real corners.
    assert np.all(np.abs(pose.attitude_deg - refined.attitude_deg) < 5 * pose.sigma[:3])


def test_errors_map_to_exceptions(camera, target, tmp_path):
    with pytest.raises(p4pcal.DetectionError) as error:
        p4pcal.detect(np.full((480, 640), 128, np.uint8), target)
    assert error.value.status == "not_found" and "9x6" in error.value.reason
    assert isinstance(error.value, p4pcal.Error) and isinstance(error.value, RuntimeError)
    with pytest.raises(p4pcal.Error, match="54 points but 10 image points"):
        p4pcal.estimate_pose(camera, target, np.zeros((10, 2)))
    with pytest.raises(p4pcal.Error, match="estimator"):
        p4pcal.estimate_pose(camera, target, np.zeros((54, 2)), estimator="fastest")
    with pytest.raises(ValueError, match="^pixel_sigma: "):
        p4pcal.estimate_pose(camera, target, np.zeros((54, 2)), pixel_sigma=-1)
    with pytest.raises(p4pcal.Error, match="no_such_dir"):
        p4pcal.pose_images(camera, target, [str(tmp_path / "no_such_dir")])


def test_a_bad_image_in_a_batch_is_reported_and_the_rest_go_on(camera, target, chessboard_images, tmp_path):
    corrupt = tmp_path / "corrupt.jpg"
    corrupt.write_bytes(open(chessboard_images[0], "rb").read()[:2000])
    rows = p4pcal.pose_images(camera, target, [chessboard_images[0], str(corrupt), chessboard_images[1]])
    assert [r.status for r in rows] == ["ok", "unreadable", "ok"]
    assert "JPEG" in rows[1].message and rows[1].to_dict()["azimuth_deg"] is None
    columns = p4pcal.pose_images(camera, target, [chessboard_images[0], str(corrupt)], as_columns=True)
    assert np.isnan(columns["azimuth_deg"][1]) and columns["status"].tolist() == ["ok", "unreadable"]
    poses = p4pcal.pose_images(camera, target, [str(corrupt)])
    assert not poses[0].ok and poses[0].status == "unreadable"
    with pytest.raises(p4pcal.Error, match="corrupt.jpg: unreadable"):
        poses[0].attitude_deg


def test_shapes_and_dtypes_are_checked(camera, target):
    with pytest.raises(ValueError, match="^pixels: .*shape \\(54, 3\\)"):
        p4pcal.estimate_pose(camera, target, np.zeros((54, 3)))
    with pytest.raises(ValueError, match="^pixels: .*shape \\(108,\\)"):
        p4pcal.estimate_pose(camera, target, np.zeros(108))
    with pytest.raises(TypeError, match="^image: .*uint8.*float64"):
        p4pcal.detect(np.zeros((480, 640)), target)
    with pytest.raises(ValueError, match="^image: .*shape \\(480, 640, 2\\)"):
        p4pcal.detect(np.zeros((480, 640, 2), np.uint8), target)


def test_the_gil_is_released_during_a_long_call(camera, target, chessboard_images):
    # A batch runs in a worker thread; the main thread sleeps a little and then notes when it woke.
    # Holding the GIL, the worker would keep the main thread asleep until its call returned; with
    # the GIL released the main thread wakes while the batch is still running. The batch (13 images
    # eight times, about half a second) is long against the 50 ms sleep.
    finished = {}

    def batch():
        p4pcal.pose_images(camera, target, chessboard_images * 8, threads=1)
        finished["at"] = time.perf_counter()

    worker = threading.Thread(target=batch)
    worker.start()
    time.sleep(0.05)
    woke = time.perf_counter()
    worker.join()
    assert woke < finished["at"] - 0.1, "the main thread did not run during pose_images"


def test_nonsense_is_refused_as_in_the_tool(camera, target):
    # Issue 16: 54 collinear pixels gave pitch -89.3 deg; pixel sigmas outside [1e-6, 1e3] px gave
    # infinite or zero covariances.
    line = np.stack([100 + 7.0 * np.arange(54), 50 + 3.0 * np.arange(54)], axis=1)
    with pytest.raises(p4pcal.Error, match="the 54 image points lie on one line"):
        p4pcal.estimate_pose(camera, target, line)
    grid = np.stack(np.meshgrid(100 + 20.0 * np.arange(9), 100 + 20.0 * np.arange(6)), axis=2).reshape(54, 2)
    for sigma in (1e300, 1e-300):
        with pytest.raises(p4pcal.Error, match=r"outside \[1e-06, 1000\] px"):
            p4pcal.estimate_pose(camera, target, grid, pixel_sigma=sigma)


def test_a_short_file_in_a_batch_is_its_own_status(camera, target, chessboard_images, tmp_path):
    # Issue 16: a 4-byte "RIFF" file threw std::out_of_range and ended the batch.
    stub = tmp_path / "stub.jpg"
    stub.write_bytes(b"RIFF")
    rows = p4pcal.pose_images(camera, target, [chessboard_images[0], str(stub)])
    assert [r.status for r in rows] == ["ok", "unreadable"]
    assert "too short to be an image" in rows[1].message


def test_detect_and_pose_options_are_their_tables(chessboard_images):
    # Issue 32: DetectOptions and ImagePoseOptions are the C++ tables (DetectOptionFields,
    # ImagePoseOptionFields): each field a property and a flag of `p4pcal pose`, and the same bad value
    # the same message from Python's class and the CLI.
    from conftest import assert_fields_are_flags, same_refusal
    assert_fields_are_flags(p4pcal.DetectOptions(), "pose")
    assert_fields_are_flags(p4pcal.DetectOptions(), "detect")
    assert_fields_are_flags(p4pcal.ImagePoseOptions(), "pose")
    assert p4pcal.DetectOptions().detector == "auto" and p4pcal.DetectOptions().circle_centre == "ellipse_fit"
    assert p4pcal.ImagePoseOptions(pixel_sigma_px=None).pixel_sigma_px == 0
    image = chessboard_images[0]
    message = same_refusal(lambda: p4pcal.DetectOptions(window_fraction=0.6),
                           "detect", "--target", TARGET_SPEC, "--images", image, "--window-fraction", "0.6")
    assert message == "window_fraction: expected a share in (0, 0.5) of the square (windows stay inside the board), got 0.6"
    message = same_refusal(lambda: p4pcal.ImagePoseOptions(max_rms_px=-1),
                           "pose", "--camera", CAMERA, "--target", TARGET_SPEC, "--images", image, "--max-rms", "-1")
    assert message == "max_rms_px: expected a finite RMS >= 0 px (0: no limit), got -1"
    with pytest.raises(ValueError, match="^detector: unknown chessboard detector 'magic' \\(known: auto, sb, classic\\)"):
        p4pcal.detect(image, TARGET_SPEC, detector="magic")
