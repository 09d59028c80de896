# SPDX-License-Identifier: Apache-2.0
"""next_view against `p4pcal next-view` on the real chessboard set: the views not yet used ranked
alike, and sampled poses returned best first."""
import cv2
import numpy as np
import pytest

import p4pcal
from conftest import TARGET_SPEC, read_csv, run_cli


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
