# SPDX-License-Identifier: Apache-2.0
"""mrcal as the oracle of p4pcal's rigs (Debian's mrcal and python3-mrcal; skipped where they are not
installed): mrcal-calibrate-cameras on the same corners (OpenCV's stereo sample, as its
stereo_calib.cpp finds them) with the same model (opencv5), board warp, no outlier rejection and no
regularisation solves the same problem, so the baseline must agree within half of p4pcal's sigma
(measured: 1e-8 mm); mrcal.triangulate with the calibration's pixel noise on that rig gives the
calibration part of lengths' sigmas, which p4pcal's must match within 15 % (measured: 0.5 %), and
the observation part of each point's (the same first-order formula: 0.1 % measured)."""
import csv
import glob
import shutil
import subprocess

import numpy as np
import pytest

from conftest import CHESSBOARD_EXIT, SOURCE_DIR, TARGET_SPEC, run_cli

mrcal = pytest.importorskip("mrcal")
cv2 = pytest.importorskip("cv2")
STEREO = SOURCE_DIR / "data" / "opencv-stereo-9x6"


def write_opencv_corners(path):
    """OpenCV's stereo_calib.cpp corners (adaptive threshold, normalised; cornerSubPix 11 x 11) in
    mrcal's corners-cache format. OpenCV labels both cameras' boards the same way round here."""
    with open(path, "w") as f:
        f.write("# filename x y level\n")
        for image in sorted(glob.glob(str(STEREO / "left*.jpg")) + glob.glob(str(STEREO / "right*.jpg"))):
            grey = cv2.imread(image, cv2.IMREAD_GRAYSCALE)
            found, corners = cv2.findChessboardCorners(grey, (9, 6), flags=cv2.CALIB_CB_ADAPTIVE_THRESH | cv2.CALIB_CB_NORMALIZE_IMAGE)
            if not found:
                f.write(f"{image} - - -\n")
                continue
            corners = cv2.cornerSubPix(grey, corners, (11, 11), (-1, -1), (cv2.TERM_CRITERIA_COUNT + cv2.TERM_CRITERIA_EPS, 30, 0.01))
            for x, y in corners.reshape(-1, 2):
                f.write(f"{image} {x:.6f} {y:.6f} 0\n")


def test_rig_baseline_and_triangulation_match_mrcal(tmp_path):
    if shutil.which("mrcal-calibrate-cameras") is None:
        pytest.skip("mrcal-calibrate-cameras is not installed: scripts/install-deps.sh installs mrcal")
    corners = tmp_path / "corners.vnl"
    write_opencv_corners(corners)
    left, right = str(STEREO / "left*.jpg"), str(STEREO / "right*.jpg")
    rig = tmp_path / "rig.yaml"
    run_cli("calibrate", "--quiet", "--target", TARGET_SPEC, "--corners", corners, "--camera", f"left={left}",
            "--camera", f"right={right}", "--image-size", "640x480", "--board-warp", "--output", rig,
            expect=CHESSBOARD_EXIT)  # opencv5 misses these cameras as it misses the left set alone: every file written
    done = subprocess.run(["mrcal-calibrate-cameras", "--corners-cache", str(corners), "--lensmodel", "LENSMODEL_OPENCV5",
                           "--focal", "530", "--object-spacing", "25", "--object-width-n", "9", "--object-height-n", "6",
                           "--imagersize", "640", "480", "--skip-outlier-rejection", "--skip-regularization",
                           "--outdir", str(tmp_path), left, right], capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    models = [mrcal.cameramodel(str(tmp_path / f"camera-{i}.cameramodel")) for i in (0, 1)]
    fs = cv2.FileStorage(str(rig), cv2.FILE_STORAGE_READ)
    baseline, baseline_sigma = fs.getNode("right").getNode("baseline").real(), fs.getNode("right").getNode("baseline_std_dev").real()
    sigma_px = fs.getNode("pixel_sigma").real()
    theirs = np.linalg.norm(models[1].extrinsics_rt_fromref()[3:])
    print(f"baseline p4pcal {baseline:.9f} +- {baseline_sigma:.4f} mm, mrcal {theirs:.9f} mm")
    assert abs(baseline - theirs) < 0.5 * baseline_sigma

    # Frame 01's corners triangulated by both, with the calibration's noise at p4pcal's pixel sigma.
    pixels = tmp_path / "pixels.csv"
    seen = {}
    with open(corners) as f, open(pixels, "w", newline="") as out:
        rows = csv.writer(out)
        rows.writerow(["point", "camera", "x_px", "y_px"])
        for line in f:
            if line.startswith("#"):
                continue
            name, x, y, _ = line.split()
            camera = "left" if name.endswith("left01.jpg") else "right" if name.endswith("right01.jpg") else None
            if camera is None:
                continue
            k = seen.setdefault(camera, [0])
            rows.writerow([f"c{k[0]}", camera, x, y])
            k[0] += 1
    lengths = [("c0", "c8"), ("c0", "c45"), ("c0", "c53"), ("c3", "c50")]
    result = tmp_path / "points.yaml"
    run_cli("triangulate", "--quiet", "--rig", rig, "--pixels", pixels, "--output", result,
            "--lengths", ",".join(f"{a}-{b}" for a, b in lengths))
    ours = cv2.FileStorage(str(result), cv2.FILE_STORAGE_READ)
    by_name = {}
    points = ours.getNode("points")
    for i in range(points.size()):
        node = points.at(i)
        by_name[node.getNode("name").string()] = node
    names = sorted({n for pair in lengths for n in pair})
    q = {n: [] for n in names}
    with open(pixels) as f:
        for row in csv.DictReader(f):
            if row["point"] in q:
                q[row["point"]].append((float(row["x_px"]), float(row["y_px"])))
    p, var_calibration, var_observation, _ = mrcal.triangulate(np.array([q[n] for n in names]), models,
                                                               q_calibration_stdev=sigma_px, q_observation_stdev=sigma_px)
    for i, n in enumerate(names):
        mine = np.sqrt(np.diag(by_name[n].getNode("observation_covariance").mat()))
        np.testing.assert_allclose(mine, np.sqrt(np.diag(var_observation[i])), rtol=0.15)
    measured = ours.getNode("lengths")
    for k, (a, b) in enumerate(lengths):
        i, j = names.index(a), names.index(b)
        d = p[i] - p[j]
        g = d / np.linalg.norm(d)
        c = var_calibration[i, :, i, :] + var_calibration[j, :, j, :] - var_calibration[i, :, j, :] - var_calibration[j, :, i, :]
        theirs_sigma = np.sqrt(g @ c @ g)
        mine_sigma = measured.at(k).getNode("sigma_calibration_mm").real()
        print(f"{a}-{b}: calibration sigma p4pcal {mine_sigma:.5f} mm, mrcal {theirs_sigma:.5f} mm")
        assert abs(mine_sigma - theirs_sigma) < 0.15 * theirs_sigma
