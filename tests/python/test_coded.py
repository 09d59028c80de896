# SPDX-License-Identifier: Apache-2.0
"""ChArUco and AprilGrid from Python (issue 19): detect gives one row per target point (NaN for a
point not seen) or, with return_ids, the ids and pixels of the points found; estimate_pose and
calibrate take the NaN rows; the same points as `p4pcal detect`."""
import cv2
import numpy as np
import p4pcal
import pytest

from conftest import SOURCE_DIR, run_cli

CHARUCO = SOURCE_DIR / "data" / "charuco-5x7-tutorial"
SPEC = "charuco:5x7:40:20:DICT_6X6_250"


def test_detect_returns_target_order_with_nan_for_points_not_seen():
    target = p4pcal.target(SPEC)
    assert len(target) == 24 and target.type == "charuco"
    image = cv2.imread(str(CHARUCO / "chocclusion_original.jpg"))
    pixels = p4pcal.detect(image, target)
    assert pixels.shape == (24, 2)
    seen = ~np.isnan(pixels[:, 0])
    assert seen.sum() == 16  # the occluded view: OpenCV's 16 corners, and no more here
    ids, found = p4pcal.detect(image, target, return_ids=True)
    assert ids.dtype.kind == "i" and list(ids) == list(np.flatnonzero(seen))
    np.testing.assert_array_equal(found, pixels[seen])


def test_the_same_points_as_the_tool(tmp_path):
    target = p4pcal.target(SPEC)
    corners = tmp_path / "c.vnl"
    run_cli("detect", "--target", SPEC, "--images", CHARUCO / "img_00.jpg", "--corners", corners, "--quiet")
    rows = [line.split() for line in corners.read_text().splitlines() if not line.startswith("#")]
    assert len(rows) == 24
    pixels = p4pcal.detect(cv2.imread(str(CHARUCO / "img_00.jpg")), target)
    for row, p in zip(rows, pixels):
        assert float(row[1]) == pytest.approx(p[0], abs=1e-9) and float(row[2]) == pytest.approx(p[1], abs=1e-9)


def test_partial_view_pose_and_calibration():
    target = p4pcal.target(SPEC)
    views = [p4pcal.detect(cv2.imread(str(CHARUCO / name)), target)
             for name in ("chocclusion_original.jpg", "img_00.jpg", "img_01.jpg")]
    calibration = p4pcal.calibrate(target, views=views, image_size=(640, 480), model="opencv4")
    assert calibration.n_points == 64  # 16 + 24 + 24: the points seen
    pose = p4pcal.estimate_pose(calibration.camera, target, views[0])
    assert pose.ok and pose.points_px.shape == (16, 2)
    with pytest.raises(p4pcal.Error, match="3 of the target's 24 points seen"):
        few = np.full((24, 2), np.nan)
        few[:3] = views[1][:3]
        p4pcal.estimate_pose(calibration.camera, target, few)
