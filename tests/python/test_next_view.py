# SPDX-License-Identifier: Apache-2.0
"""next_view against `p4pcal next-view` on the real chessboard set: the views not yet used ranked
alike, and sampled poses returned best first."""
import cv2
import numpy as np
import pytest

import p4pcal
from conftest import TARGET_SPEC, assert_fields_are_flags, read_csv, run_cli, same_refusal


@pytest.fixture(scope="module")
def split(chessboard_images):
    return chessboard_images[:8], chessboard_images[8:]


@pytest.fixture(scope="module")
def calibration(split):
    return p4pcal.calibrate(p4pcal.target(TARGET_SPEC), split[0], threads=1)


def test_listed_candidates_are_ranked_as_the_tool_ranks_them(calibration, split, tmp_path):
    target = p4pcal.target(TARGET_SPEC)
    used, fresh = split
    candidates = [p4pcal.detect(cv2.imread(p), target) for p in fresh]
    result = p4pcal.next_view(calibration, target, candidates=candidates)
    assert result["unit"] == "px" and len(result["candidates"]) == len(fresh)
    run_cli("detect", "--target", TARGET_SPEC, "--corners", tmp_path / "fresh.corners", *fresh)
    run_cli("next-view", "--target", TARGET_SPEC, "--candidates", tmp_path / "fresh.corners",
            "--csv", tmp_path / "ranked.csv", "--quiet", *used)
    header, rows = read_csv(tmp_path / "ranked.csv")
    assert header[:4] == ["rank", "image", "expected_objective", "unit"]
    by_name = {f"candidate {i}": path for i, path in enumerate(fresh)}
    assert [by_name[c["image"]] for c in result["candidates"]] == [r["image"] for r in rows]
    # The CSV's 6 significant digits.
    np.testing.assert_allclose([c["expected_objective"] for c in result["candidates"]],
                               [float(r["expected_objective"]) for r in rows], rtol=1e-5)


def test_sampled_poses_best_first(calibration):
    result = p4pcal.next_view(calibration, p4pcal.target(TARGET_SPEC), count=3, samples=300)
    objectives = [c["expected_objective"] for c in result["candidates"]]
    assert len(objectives) == 3 and objectives == sorted(objectives)
    assert objectives[0] < result["current_objective"]
    assert result["candidates"][0]["outline_px"].shape == (65, 2)


def test_bad_objective_and_target_are_errors(calibration):
    with pytest.raises(p4pcal.Error, match="objective"):
        p4pcal.next_view(calibration, p4pcal.target(TARGET_SPEC), objective="best")
    with pytest.raises(ValueError, match="target"):
        p4pcal.next_view(calibration, p4pcal.target("checkerboard:8x6:25"))


def test_feasible_poses_are_one_table_with_the_cli(calibration, chessboard_images):
    # Issue 32: next_view's sampled-pose bounds were keywords checked with their own messages
    # ("a tilt of 0 to less than 90 deg" here, "--max-tilt: ..." there). Now FeasiblePoses' table
    # makes both: the same names (CLI: without the unit), the same message for the same bad value.
    target = p4pcal.target(TARGET_SPEC)
    assert {"min_distance_mm", "max_distance_mm", "max_tilt_deg", "samples", "seed"} <= set(p4pcal.FeasiblePoses().to_dict())
    assert_fields_are_flags(p4pcal.FeasiblePoses(), "next-view")
    message = same_refusal(lambda: p4pcal.next_view(calibration, target, max_tilt_deg=95.0),
                           "next-view", "--target", TARGET_SPEC, "--max-tilt", "95", *chessboard_images[:8])
    assert message == "max_tilt_deg: expected a tilt of 0 to less than 90 deg, got 95"
    # An options value and a keyword over it; a name of neither table is refused with the names.
    feasible = p4pcal.FeasiblePoses(samples=200, seed=3)
    a = p4pcal.next_view(calibration, target, count=1, feasible=feasible)
    b = p4pcal.next_view(calibration, target, count=1, samples=200, seed=3)
    assert a["candidates"][0]["expected_objective"] == b["candidates"][0]["expected_objective"]
    with pytest.raises(TypeError, match="next_view\\(\\) got an unexpected keyword argument 'tilt'"):
        p4pcal.next_view(calibration, target, tilt=10)
