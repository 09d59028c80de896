#!/usr/bin/env python3
# SPDX-License-Identifier: Apache-2.0
"""Writes docs/performance.md from the JSON of one run of the three benchmarks (make bench).

Every figure is the median of the repetitions (CPU time per call for single-threaded calls,
real time for the threaded ones); first calls in the process are reported apart. Usage:
  performance_md.py POSE.json DETECT.json CALIBRATE.json SPLINED.json MRCAL.json OUTPUT.md [RIG.json]
(SPLINED.json: splined_bench's; MRCAL.json: bench/mrcal_splined.py's.)
"""
import json
import sys


def load(path):
    with open(path) as f:
        data = json.load(f)
    medians, singles = {}, {}
    runs = {}  # every repetition, by run name
    for b in data["benchmarks"]:
        if b.get("run_type") == "iteration":
            runs.setdefault(b["run_name"], []).append(b)
        if b.get("aggregate_name") == "median":
            medians[b["run_name"]] = b
        elif b.get("run_type") == "iteration" and b.get("repetitions", 1) == 1:
            singles[b["run_name"]] = b
        elif b.get("run_type") == "aggregate" and b.get("aggregate_name") in ("BigO", "RMS"):
            medians[b["name"]] = b
    # The fastest repetition, for a baseline whose repetitions disagree (see the batch section).
    for name, bs in runs.items():
        medians[name + "@fastest"] = min(bs, key=lambda b: b["real_time"])
    return data["context"], medians, singles


# OpenCV's solvePnP IPPE on the seed square (Pose/opencv_ippe/square4, µs) on the machine the
# absolute floors were measured on (docs/performance.md of 2026-12-18).
REFERENCE_IPPE_SQUARE4_US = 13.9


def us(b, real=False):
    """Time per call in microseconds."""
    scale = {"ns": 1e-3, "us": 1.0, "ms": 1e3, "s": 1e6}[b["time_unit"]]
    return (b["real_time"] if real else b["cpu_time"]) * scale


def fmt(x, digits=3):
    if x >= 100:
        return f"{x:,.0f}".replace(",", " ")
    return f"{x:.{digits}g}"


def splined_section(w, splined_json, mrcal_json):
    _, splined, _ = load(splined_json)
    with open(mrcal_json) as f:
        theirs = json.load(f)
    ours = splined["Calibrate/p4pcal/splined/iterations:1/real_time"]
    ours_s = us(ours, real=True) / 1e6
    w("## Splined calibration against mrcal (`Calibrate/p4pcal/splined`, one thread, s)\n")
    w("186 synthetic views of a 10 x 10 chessboard (30 mm) by a 6016 x 4016 camera (f 4000 px, opencv5")
    w("distortion), 0.3 px noise, `splined:3:30:20:80` (1204 intrinsics), board warp, no outlier rejection")
    w("(bench/splined_bench.cc). p4pcal from its own start: the opencv8 fit, the knots, the splined solve,")
    w("then the covariance of every knot, two 32 x 24 projection-uncertainty grids and the residual tests.")
    w("mrcal 2.2 on the same views written as its corners cache (bench/mrcal_splined.py):")
    w("`mrcal-calibrate-cameras` with the same model, focal seed, board and warp, end to end (its seeding")
    w("stages and the splined solve; it computes no uncertainty), and `mrcal.optimize` re-solving from its")
    w("own solution. Real time, medians of the repetitions; peak resident memory of the process.\n")
    if "skipped" in theirs:
        w(f"p4pcal: {ours_s:.3g} s. mrcal: {theirs['skipped']}.\n")
        return
    mrcal_s = theirs["calibrate_wall_median_s"]
    w("| run | s | peak MB | pixel RMS per point, px |")
    w("|---|---|---|---|")
    w(f"| p4pcal `Calibrate` ({ours.get('iterations', 0):.0f} iterations, {100 * ours.get('solve_share', 0):.0f} % "
      f"solving) | {ours_s:.3g} | {ours.get('peak_rss_mb', 0):.0f} | {ours.get('rms_px', 0):.4f} |")
    w(f"| `mrcal-calibrate-cameras` | {mrcal_s:.3g} | {theirs['peak_rss_mb']:.0f} | {theirs['rms_px']:.4f} |")
    w(f"| `mrcal.optimize` from its own solution | {theirs['resolve_wall_s']:.3g} | | |")
    w("")
    verdict = "met" if ours_s < mrcal_s else "NOT met"
    w(f"p4pcal / mrcal-calibrate-cameras: {ours_s / mrcal_s:.2f} (floor, issue 31: faster than mrcal from p4pcal's")
    w(f"own start: {verdict}); first call in the process {ours.get('first_call_ms', 0) / 1e3:.3g} s. Both fits reach")
    w("the noise (p4pcal's RMS is checked against 0.3 sqrt(2 (1 - P/N)) before timing); they differ by")
    w("mrcal's core (its stereographic fit's, p4pcal's the opencv8 start's). p4pcal's time includes the")
    w("uncertainty mrcal does not compute (the share not solving, above); mrcal's re-solve from its own")
    w("solution converges at once on these synthetic views (the issue's 63 s was its re-solve of a real")
    w("set of 186 views). What made p4pcal's solve fast:")
    w("one Ceres residual block per group of a view's points that share a B-spline patch, holding only")
    w("that patch's knots (and a margin where a point is within a quarter interval of the patch's edge),")
    w("so that the Schur elimination multiplies 16-36 knots per group rather than a view by every knot it")
    w("reaches (132.6 -> 27 s); Jets of the pose and warp only while the core is held; a stopping rule in")
    w("chi^2 (a step changing chi^2 by less than 1e-4 ends the solve: 27 -> 13 s, the final cost equal to")
    w("7 digits); the observability check by Cholesky and power iteration instead of an eigendecomposition")
    w("of the 1204-wide information, and the grids by the Schur blocks' linearity in the cell's point.\n")


def rig_section(w, rig_json):
    _, rig, _ = load(rig_json)
    ours, cv = us(rig["Calibrate/p4pcal/stereo13"]) / 1e3, us(rig["Calibrate/opencv/stereo13"]) / 1e3
    w("## Rigs (`rig_bench`: `Calibrate/.../stereo13`, `Triangulate/.../1e5`, one thread)\n")
    w("`Calibrate/p4pcal/stereo13`: `CalibrateRig` on OpenCV's stereo sample's own corners (13 pairs; both")
    w("cameras alone, the joint solve and its covariance); `Calibrate/opencv/stereo13`: what a user would")
    w("run, `cv::calibrateCamera` of each camera then `cv::stereoCalibrate` (CALIB_USE_INTRINSIC_GUESS), no")
    w("uncertainty; the benchmark first checks that both give T within 0.01 mm. `Triangulate/p4pcal/1e5`:")
    w("1e5 points of that rig with their full covariance, the calibration's part and the pixels' (first")
    w("checked against their exact positions, 1e-6 mm); `Triangulate/opencv/1e5`: `cv::undistortPoints`")
    w("then `cv::triangulatePoints` (linear, no covariance). docs/rig.md.\n")
    w("| call | p4pcal, ms | OpenCV, ms | ratio | floor |")
    w("|---|---|---|---|---|")
    w(f"| stereo13 | {fmt(ours)} | {fmt(cv)} | {ours / cv:.3g} | faster than OpenCV: {'met' if ours < cv else 'NOT met'} |")
    tp = us(rig["Triangulate/p4pcal/1e5/real_time"], real=True) / 1e3
    tc = us(rig["Triangulate/opencv/1e5/real_time"], real=True) / 1e3
    w(f"| Triangulate 1e5 | {fmt(tp)} | {fmt(tc)} | {tp / tc:.3g} | 1000 ms: {'met' if tp <= 1000 else 'NOT met'} |")
    w(f"\nFirst calls in the process: stereo13 {rig['Calibrate/p4pcal/stereo13'].get('first_call_ms', 0):.0f} ms "
      f"(OpenCV {rig['Calibrate/opencv/stereo13'].get('first_call_ms', 0):.0f} ms), Triangulate "
      f"{rig['Triangulate/p4pcal/1e5/real_time'].get('first_call_ms', 0):.0f} ms.\n")


def pose_sections(w, pose):
    """Pose per call and the ratios to OpenCV."""
    w("## Pose per call, µs (CPU time)\n")
    w("Scene: the seed camera (f = 6363.6 px, 4096 x 4096) at (30, 5, 5) deg, T = (100, 100, 2000) mm,")
    w("0.3 px Gaussian noise, 64 draws cycled; no distortion.\n")
    w("| method | square4 | grid9x6 | what it returns |")
    w("|---|---|---|---|")
    rows = [("paper", "seed eq. 7-11"), ("closed_form", "the same, nearest rotation"),
            ("refined", "closed form + refinement (+ mirror when a contender)"),
            ("refined_cov", "the same + the 6x6 covariance"),
            ("opencv_ippe_square", ""), ("opencv_ippe", ""), ("opencv_sqpnp", ""),
            ("opencv_iterative", ""), ("opencv_refine_lm", "IPPE + solvePnPRefineLM")]
    for name, what in rows:
        cells = []
        for target in ("square4", "grid9x6"):
            b = pose.get(f"Pose/{name}/{target}")
            cells.append(fmt(us(b)) if b else "–")
        w(f"| `Pose/{name}` | {cells[0]} | {cells[1]} | {what} |")
    w("")
    w("## Ratios (p4pcal / OpenCV; below 1 is faster)\n")
    w("| comparison | square4 | grid9x6 | floor (issue 9) |")
    w("|---|---|---|---|")
    for a, b, floor in [("closed_form", "opencv_ippe", 0.25), ("refined_cov", "opencv_iterative", 0.5),
                        ("refined", "opencv_refine_lm", None)]:
        cells, met = [], True
        for target in ("square4", "grid9x6"):
            x, y = pose.get(f"Pose/{a}/{target}"), pose.get(f"Pose/{b}/{target}")
            r = us(x) / us(y)
            met = met and (floor is None or r <= floor)
            cells.append(f"{r:.2f}")
        verdict = "" if floor is None else f"<= {floor}: {'met' if met else 'NOT met'}"
        w(f"| {a} / {b} | {cells[0]} | {cells[1]} | {verdict} |")
    w("")



def throughput_sections(w, pose):
    """Monte Carlo throughput, the design search, fisheye projection, budget cost."""
    w("## Monte Carlo throughput (`Simulate/<estimator>`: one attitude, trials per second, real time)\n")
    w("| estimator | 1 thread | 2 threads | speed-up | floor at 2 threads |")
    w("|---|---|---|---|---|")
    for e, floor in [("paper", 3e6), ("refined", 1e6)]:
        one = pose[f"Simulate/{e}/threads:1/real_time"]["items_per_second"]
        two = pose[f"Simulate/{e}/threads:2/real_time"]["items_per_second"]
        w(f"| {e} | {one:,.0f} | {two:,.0f} | {two / one:.2f} | {floor:,.0f}: {'met' if two >= floor else 'NOT met'} |"
          .replace(",", " "))
    w("")

    if "Design/seed_square/real_time" in pose:
        t = us(pose["Design/seed_square/real_time"], real=True) / 1e6  # s
        w("## Design search (`Design/seed_square`: `p4pcal design` on the seed's case, one thread)\n")
        w("61 squares (200-800 mm) by the budget at 9 attitudes and 2 estimators, then the Monte Carlo")
        w("confirmation of the one found (10 000 trials per attitude and estimator): docs/design.md.\n")
        w("| search | s | floor |")
        w("|---|---|---|")
        w(f"| seed square, 0.022, 0.165, 0.165 deg | {t:.3f} | 10 s: {'met' if t <= 10 else 'NOT met'} |")
        w("")

    lens = [(name, label) for name, label in [("Lens/kb4/p4pcal", "kb4 `ProjectKb4`"),
                                              ("Lens/kb4/opencv_fisheye_projectPoints", "kb4 `cv::fisheye::projectPoints`"),
                                              ("Lens/ds/p4pcal", "double sphere `ProjectDs`")] if name in pose]
    if lens:
        w("## Fisheye projection per point (`Lens/<model>/...`, ns; 1000 points up to 89 deg off the axis)\n")
        w("Issue 20's lens core (base/lens_models.h), not yet used by calibrate or pose: the real fisheye")
        w("set's kb4 intrinsics against OpenCV's projection of the same points, and a double-sphere lens.\n")
        w("| projection | ns per point | ratio to OpenCV |")
        w("|---|---|---|")
        opencv = us(pose["Lens/kb4/opencv_fisheye_projectPoints"]) if "Lens/kb4/opencv_fisheye_projectPoints" in pose else None
        for name, label in lens:
            t = us(pose[name])  # us per call of 1000 points: ns per point
            w(f"| {label} | {t:.1f} | {t / opencv:.2f} |" if opencv else f"| {label} | {t:.1f} | |")
        w("")

    w("## Budget cost against the number of points (`Budget/<estimator>/side:<s>`, ms)\n")
    w("A side x side checkerboard over the seed square's 450 mm (side 2: the seed square itself), one")
    w("attitude; Google Benchmark's O(n) fit gives the cost per point.\n")
    w("| estimator | 4 | 16 | 100 | 900 | 10 000 | per point (fit) | fit RMS |")
    w("|---|---|---|---|---|---|---|---|")
    for e in ("closed_form", "refined"):
        cells = [fmt(us(pose[f"Budget/{e}/side:{s}"]) / 1e3) for s in (2, 4, 10, 30, 100)]
        big_o = pose.get(f"Budget/{e}_BigO")
        rms = pose.get(f"Budget/{e}_RMS")
        per_point = f"{big_o['cpu_coefficient'] * {'ns': 1e-3, 'us': 1.0, 'ms': 1e3}[big_o['time_unit']]:.2f} µs" if big_o else "–"
        fit = f"{100 * rms['rms']:.0f} %" if rms else "–"
        w(f"| {e} | {' | '.join(cells)} | {per_point} | {fit} |")
    w("")



def detection_sections(w, detect, cold):
    """Detection per image."""
    w("## Detection per image, ms (CPU time; first call in the process apart)\n")
    w("| target and image | p4pcal `DetectTarget` | first call | bare OpenCV | ratio |")
    w("|---|---|---|---|---|")
    for key, label, cv_keys in [
            ("checkerboard", "checkerboard 9x6, real 640x480 (left01)",
             [("opencv_classic_subpix11", "`findChessboardCorners` + `cornerSubPix` 11x11"), ("opencv_sb", "`findChessboardCornersSB`")]),
            ("circles7x5", "circles 7x5, rendered 1280x960, 40 deg tilt", [("opencv_findcirclesgrid", "`findCirclesGrid`")]),
            ("seed_square", "seed square, rendered 4096x4096", [("opencv_blobs", "`SimpleBlobDetector::detect`")])]:
        ours = us(detect[f"Detect/{key}/p4pcal"]) / 1e3
        first = cold.get(f"Cold/{key}/p4pcal/iterations:1/repeats:1")
        theirs = [(us(detect[f"Detect/{key}/{k}"]) / 1e3, what) for k, what in cv_keys]
        w(f"| {label} | {fmt(ours)} | {fmt(us(first) / 1e3) if first else '–'} | "
          f"{'; '.join(f'{fmt(t)} {what}' for t, what in theirs)} | {'; '.join(f'{ours / t:.2f}' for t, _ in theirs)} |")
    w("")
    w("The seed square: one Otsu threshold and connected components at <= 1024 px, then the centres")
    w("measured at full resolution (SimpleBlobDetector thresholds the full image at 18 levels; p4pcal falls")
    w("back to it only when the fast blobs hold no square). Circle grids: `findCirclesGrid` given the same")
    w("fast blob detector first (then the tuned and the default SimpleBlobDetector when it finds no grid),")
    w("then p4pcal's ellipse-fit centres. Checkerboards: OpenCV's classic detector with flags 0 (its")
    w("histogram binarisation and one global threshold) first, then with its default flags (adaptive")
    w("thresholds on the equalised image), then p4pcal's sub-pixel measurement in two passes (windows from")
    w("the coarse, then from the refined corners); on left01, which the default flags find at once, that")
    w("measurement is the difference in time. On the real set's harder views the first attempt takes")
    w("about half the time of the default flags (the batch below).\n")



def coded_section(w, detect):
    """Coded targets and full-resolution chessboards."""
    w("## Coded targets and full-resolution chessboards, ms per image (CPU time) and points found\n")
    w("Real frames in `data/`; the OpenCV calls a user would otherwise make, in the same binary. Floors")
    w("(issue 19): coded targets no slower than OpenCV while finding more; chessboards at 4096 x 3072 and")
    w("6016 x 4016 within 200 ms on one thread.\n")
    w("| target and image | p4pcal | points | OpenCV | its points | ratio | floor |")
    w("|---|---|---|---|---|---|---|")
    for key, label, cv_key, cv_what, floor in [
            ("charuco", "ChArUco 5x7, tutorial img_00 (640x480)", "opencv_aruco_interpolate",
             "`detectMarkers` + `interpolateCornersCharuco`", "ratio"),
            ("charuco_occluded", "ChArUco 5x7, tutorial chocclusion_original (640x480, occluded)",
             "opencv_aruco_interpolate", "`detectMarkers` + `interpolateCornersCharuco`", "ratio"),
            ("aprilgrid_euroc", "AprilGrid 6x6, EuRoC (752x480)", "opencv_aruco_2bit", "`detectMarkers`, 36h11, 2-bit border", "ratio"),
            ("aprilgrid_tum_vi", "AprilGrid 6x6, TUM-VI 16-bit fisheye (1024x1024)", "opencv_aruco_2bit",
             "`detectMarkers`, 36h11, 2-bit border", "ratio"),
            ("checkerboard_4096x3072", "checkerboard 9x6, left01 scaled to 4096x3072", "opencv_classic/iterations:1",
             "`findChessboardCorners` (default flags)", "200"),
            ("checkerboard_6016x4016", "checkerboard 9x6, left01 scaled to 6016x4016", "opencv_classic/iterations:1",
             "`findChessboardCorners` (default flags)", "200")]:
        ours_b = detect.get(f"Detect/{key}/p4pcal")
        theirs_b = detect.get(f"Detect/{key}/{cv_key}")
        if not ours_b or not theirs_b:
            continue
        ours, theirs = us(ours_b) / 1e3, us(theirs_b) / 1e3
        ratio = ours / theirs
        met = (ratio <= 1 and ours_b.get("points", 0) >= theirs_b.get("points", 0)) if floor == "ratio" else ours <= 200
        w(f"| {label} | {fmt(ours)} | {ours_b.get('points', 0):.0f} | {fmt(theirs)} {cv_what} | "
          f"{theirs_b.get('points', 0):.0f} | {ratio:.2f} | {'met' if met else 'NOT met'} |")
    w("")
    w("p4pcal's coded-target detection runs OpenCV's `detectMarkers` with its smallest threshold window")
    w("(3 px) alone, then the checks, the prediction and decoding of missing markers and the sub-pixel")
    w("corners; the default's other windows (13 and 23 px) run only for a marker the found ones put inside")
    w("the image that the prediction could not reach, or when fewer than 2 are found (then p4pcal costs")
    w("OpenCV's call and that work). A marker predicted in view and not decoded there (the occluded")
    w("view's four) is taken as occluded. Chessboards: the search on a reduction to 2^20 px, the corners")
    w("measured at full resolution.\n")



def batch_section(w, detect):
    """Batch pose: detection, pose and covariance, real time."""
    w("## Batch pose (detection + pose + covariance, real time)\n")
    w("| set | threads | images/s | against |")
    w("|---|---|---|---|")
    blobs = detect.get("Batch/seed_square_opencv_blobs/real_time@fastest")
    for t in (1, 2):
        b = detect[f"Batch/pose/threads:{t}/real_time"]
        w(f"| 13 real 640x480 chessboard views | {t} | {b['items_per_second']:.0f} | floor 400 at 2 threads: "
          f"{'met' if t == 1 or b['items_per_second'] >= 400 else 'NOT met'} |" if t == 2 else
          f"| 13 real 640x480 chessboard views | {t} | {b['items_per_second']:.0f} | |")
    for t in (1, 2):
        b = detect[f"Batch/seed_square_pose/threads:{t}/real_time"]
        ratio = us(b, True) / us(blobs, True) if blobs else float("nan")
        w(f"| nine 4096x4096 seed-square images (decoding included) | {t} | {b['items_per_second']:.1f} | "
          f"{ratio:.2f} x nine bare blob detections on the decoded images (fastest repetition)"
          + (f": {'met' if ratio <= 1 else 'NOT met'} |" if t == 2 else " |"))
    w("")
    w("The nine bare `SimpleBlobDetector::detect` calls are compared at their fastest repetition (floor:")
    w("p4pcal no slower at 2 threads). Their repetitions disagree from run to run, from 0.36 s to 11 s for")
    w(f"the nine (the median of this run: {us(detect['Batch/seed_square_opencv_blobs/real_time'], True) / 1e3:.0f} ms), unexplained; the fastest is the")
    w("comparison least favourable to p4pcal. p4pcal's time includes decoding: 8-bit gray PNGs are inflated")
    w("by libdeflate and unfiltered by p4pcal (src/vision/png_gray.cc), about 7 ms for a 16 Mpx seed image against")
    w("73 ms for libpng (measured apart, warm buffers), and each thread keeps its decode buffers from image to")
    w("image: on this machine a page fault costs several microseconds, and fresh 16 Mpx buffers per image")
    w("cost more than the decoding itself.\n")
    w("On the chessboard set OpenCV's detector is the limit (profile below); the cheapest binarisation")
    w("first is what moved the batch from about 300 to above 400 images/s.\n")



def calibration_section(w, calib):
    """Intrinsic calibration, the solve alone."""
    w("## Intrinsic calibration, the solve alone (ms, CPU time)\n")
    w("Detection excluded: both solvers get the same corners (left13: the real 9x6 set's 13 views as p4pcal")
    w("detects them; synthetic120: 120 views of a 9x6 board by a 1280x960 camera with distortion, 0.3 px")
    w("noise). Model `opencv5`, OpenCV's default flags and stopping rule; the benchmark first checks that")
    w("both reach the same minimum (RMS to 1e-5 relative, fx within a standard deviation). fisheye29: the")
    w("real fisheye set's 29 views as p4pcal detects them, model `kb4` against `cv::fisheye::calibrate`")
    w("(FIX_SKEW, RECOMPUTE_EXTRINSIC; it computes no standard deviations, so its extended column is the")
    w("same call); p4pcal's time includes its focal-length search start.\n")
    w("| set | p4pcal `Calibrate` | `cv::calibrateCamera` | ratio | extended (std devs) | ratio |")
    w("|---|---|---|---|---|---|")
    for s, label in (("left13", "left13 (702 points)"), ("synthetic120", "synthetic120 (6480 points)"),
                     ("fisheye29", "fisheye29, kb4 (1566 points)")):
        ours = us(calib[f"Calibrate/p4pcal/{s}"]) / 1e3
        cv = us(calib[f"Calibrate/opencv/{s}"]) / 1e3
        ext = us(calib[f"Calibrate/opencv_extended/{s}"]) / 1e3
        w(f"| {label} | {fmt(ours)} | {fmt(cv)} | {ours / cv:.3g} | {fmt(ext)} | {ours / ext:.3g} |")
    w("")
    w("p4pcal's time includes what OpenCV does not compute: the intrinsics' covariance with the poses")
    w("marginalised, every view's pose covariance, two 32x24 projection-uncertainty grids and the verdict's")
    w("residual tests (calibration/residual_tests.h: about a tenth of the time, 85 -> 94 ms on synthetic120")
    w("when they came in, OpenCV's own time unchanged). The solve uses")
    w("Ceres' dense Schur complement over the views' poses, linear in the number of views; OpenCV 4.6's")
    w("`calibrateCamera` solves the full normal equations, cubic in it.\n")



def next_view_section(w, calib):
    """Which view next."""
    if "NextView/1000" not in calib:
        return
    one = us(calib["NextView/1000"]) / 1e3  # ms
    search = calib["NextView/search"]
    recal = calib["NextView/opencv_recalibrate_10"]
    per_candidate_cv = 1e3 / recal["items_per_second"]  # ms per candidate
    w("## Which view next (`NextView/...`: after the left13 calibration, one thread)\n")
    w("`NextView/1000`: the planner built from the 13-view 9 x 6 calibration and 1000 feasible candidate")
    w("poses scored (the worst projection uncertainty at the working range with each, first order);")
    w("`NextView/search`: `SuggestViews`' defaults (1000 poses sampled, those feasible scored, the best 8")
    w("refined by 60 steps each); `NextView/opencv_recalibrate_10`: what a user would otherwise do,")
    w("`cv::calibrateCamera` (extended, for its standard deviations) with each candidate added. docs/next-view.md.\n")
    w("| call | ms | per candidate, ms | ratio to OpenCV per candidate | floor |")
    w("|---|---|---|---|---|")
    w(f"| NextView/1000 | {fmt(one)} | {one / 1000:.3g} | {(one / 1000) / per_candidate_cv:.2g} | 500 ms: "
      f"{'met' if one <= 500 else 'NOT met'} |")
    scored = search.get("scored", 0)
    w(f"| NextView/search ({search.get('feasible', 0):.0f} feasible, {scored:.0f} scored) | {fmt(us(search) / 1e3)} | "
      f"{(us(search) / 1e3) / max(scored, 1):.3g} | | |")
    w(f"| opencv recalibration | {fmt(10 * per_candidate_cv)} (10) | {per_candidate_cv:.3g} | 1 | |")
    w(f"\nFirst call of NextView/1000 in the process: {calib['NextView/1000'].get('first_call_ms', 0):.0f} ms.\n")
    w("For a parametric lens the splined model's grid costs a little: NextView/1000 was 67.6 ms before the")
    w("grid's matrices became dynamic (the knots' columns), 73.9 ms after (f187fcd, this machine,")
    w("2026-12-24), and is what the table says with each cell's uncertainty from its nonzero columns and")
    w("the grid's H (projection_uncertainty.cc), which a splined lens needs (a cell there costs 44 columns")
    w("squared instead of 1216).\n")



def profile_section(w):
    """Where the time goes (perf record), by hand."""
    w("## Where the time goes (perf record, one thread)\n")
    w("Shares of samples by function, measured with `perf record -g` on the benchmark named, 2026-12-12:\n")
    w("- `Pose/closed_form/grid9x6` (earlier, normal equations by Eigen's outer product): the 8 x 8")
    w("  normal equations 26 %, the target's coincident-point check 29 %; accumulating the upper triangle")
    w("  took it from 5.3 to 3.8 µs, and the target's checks on every call became the largest share.")
    w("- `Pose/refined_cov/grid9x6`: the analytic Jacobian and the accumulated normal equations 43 %")
    w("  (`WithLocalJacobian` 23 %, `Accumulate` 20 %), the covariance 12 % plus its eigenvalues 5 %, the")
    w("  target's checks 6 %, the Levenberg-Marquardt loop 5 %, the closed form's solve 3 %. Before this")
    w("  (Jets and ceres::TinySolver): the Jets 20 %, TinySolver's dynamic-size J^T J 13 % and step 12 %.")
    w("- `Simulate/paper`: seeding a `std::mt19937_64` per trial was 34 % (now SplitMix64), Eigen's 8 x 8")
    w("  LDLT 28 % and the polar-method Gaussian draws 20 % (now the ziggurat). A fixed-size pivoted 8 x 8")
    w("  LDLT then still took 46 %: it ignored the zero blocks of eq. 8's normal equations, which are now")
    w("  eliminated by their structure (the 3 x 3 block shared by both image axes, then a 2 x 2 Schur")
    w("  complement, src/estimators/closed_form.cc): 3.11 -> 2.34 ms for the benchmark's 6003 trials on one thread")
    w("  (ad hoc A/B in one harness). Now: the linear solve 26 %, the rest of the closed form 20 % (the")
    w("  pose from the homography 12 %, the normalisations 8 %), projecting the truth 10 %, the attitude's")
    w("  atan2 9 %, the trial's noise 9 %; about 0.38 µs a trial. Two threads: within one process the")
    w("  rows each started their own threads (about 47 µs a thread on this VM, and a cold start), so all")
    w("  rows' trials now run as one sequence, in guided blocks that shrink to one trial at the end;")
    w("  2.16 -> 1.97 ms before the solver change. Two single-thread processes side by side run at full")
    w("  speed each, so what remains of the 2-thread loss is inside the process.")
    w("- `Simulate/refined`: the normal equations 36 % (`Accumulate` with the rotation and J_l 25 %,")
    w("  `WithLocalJacobian` 11 %) plus one sincos per evaluation 3 %, the Levenberg-Marquardt loop with")
    w("  its 6 x 6 LDL^T 16 %, the closed form 13 % (its nearest rotation 4 %), `RefinePose`'s setup, the")
    w("  mirror start and the rotation vector 9 %, the attitude's atan2 3 %; about 1.9 µs a trial. The")
    w("  LDL^T's loops had been left rolled by GCC (98 ns a solve, 33 ns unrolled in full, bit-identical);")
    w("  the final pixel error now comes from the last evaluation. A refinement takes about 4 iterations")
    w("  from the closed form at the default tolerances (function 1e-12, gradient 1e-14, parameter 1e-12):")
    w("  Gauss-Newton converges linearly here (steps 5e-2, 2e-3, 1e-5, 3e-7: the residuals of 4 points")
    w("  with 2 degrees of freedom are not zero), so fewer iterations would need looser tolerances, which")
    w("  change answers. The 1 M floor is met with little margin: this machine's run-to-run noise is a")
    w("  few per cent.")
    w("- `Batch/seed_square_pose`: PNG decoding 23 % (unfiltering 17 %, libdeflate 6 %), OpenCV imgproc")
    w("  41 % (the reduced image, its threshold and components, the full-resolution windows), p4pcal's")
    w("  centre measurement about 20 % (a sort for the window's levels 7 %), the kernel 4 %.")
    w("- `Batch/pose` on the real chessboard set: OpenCV 61 % (imgproc 49 %, core 7 %, calib3d 5 %), the")
    w("  kernel 13 %, libjpeg 7 %, TBB 6 %, p4pcal's pose, mirror test and covariance about 6 %.\n")


def main(pose_json, detect_json, calibrate_json, splined_json, mrcal_json, output, rig_json=None):
    context, pose, _ = load(pose_json)
    _, detect, cold = load(detect_json)
    _, calib, _ = load(calibrate_json)
    out = []
    w = out.append
    w("# Performance\n")
    w("Generated by `make bench` (bench/performance_md.py from one run of `pose_bench`, `detect_bench`,")
    w("`calibrate_bench`, `splined_bench` and `rig_bench`, Google Benchmark, Release, 3 repetitions, and of")
    w("bench/mrcal_splined.py): every figure is the median of the")
    w(f"repetitions. Machine: {context.get('num_cpus')} cores at {context.get('mhz_per_cpu')} MHz, "
      f"Debian 12, GCC 12, Ceres 2.1, OpenCV 4.6 ({context.get('date', '')[:10]}).")
    w("OpenCV runs in the same binary on the same input. Every benchmark first checks, outside the timed")
    w("loop, that its result equals the reference path (pose to 1e-9, covariance equal to")
    w("`ceres::Covariance` to 1e-9, detections complete) and reports an error instead of a time otherwise.\n")
    # The floors in absolute rates (trials/s, images/s, ms) were set on the machine of 2026-12-18;
    # the same-binary ratios to OpenCV do not depend on the machine, those rates do.
    speed = us(pose["Pose/opencv_ippe/square4"]) / REFERENCE_IPPE_SQUARE4_US
    w(f"This machine ran OpenCV's `solvePnP` IPPE (square4) in {speed:.2g} times the time of the machine the")
    w("absolute floors below were set on (2026-12-18, 13.9 µs): judge the ratios to OpenCV first, and an")
    w("absolute floor (trials/s, images/s, ms) on a machine whose factor is near 1.\n")

    pose_sections(w, pose)
    throughput_sections(w, pose)
    detection_sections(w, detect, cold)
    coded_section(w, detect)
    batch_section(w, detect)
    calibration_section(w, calib)
    splined_section(w, splined_json, mrcal_json)
    if rig_json:
        rig_section(w, rig_json)

    next_view_section(w, calib)
    profile_section(w)
    with open(output, "w") as f:
        f.write("\n".join(out))


if __name__ == "__main__":
    main(*sys.argv[1:8])
