#!/usr/bin/python3
# SPDX-License-Identifier: Apache-2.0
"""mrcal 2.2 on splined_bench's views (issue 31's comparison), for bench/performance_md.py.

    bench/mrcal_splined.py BUILD/bench/splined_bench OUT.json [--repetitions N]

splined_bench --write_corners writes the 186 views as mrcal's corners cache; then, N times,
mrcal-calibrate-cameras on it with the same model, seed focal length, board and warp, no outlier
rejection (wall and CPU time, peak memory of the child), and once mrcal.optimize() re-solving from
mrcal's own solution (the issue's "re-solve" figure). Its pixel RMS per point is recorded beside
p4pcal's so that performance_md.py can say whether both reached the same fit. Writes
{"skipped": reason} when mrcal is not installed.
"""
import argparse
import json
import os
import resource
import shutil
import statistics
import subprocess
import sys
import tempfile
import time

LENSMODEL = "LENSMODEL_SPLINED_STEREOGRAPHIC_order=3_Nx=30_Ny=20_fov_x_deg=80"


def pixel_rms(inputs):
    import mrcal
    import numpy as np
    x = mrcal.optimizer_callback(**inputs, no_jacobian=True)[1]
    pixel = x[:mrcal.num_measurements_boards(**inputs)]
    return float(np.sqrt(2 * np.mean(pixel ** 2)))  # per point, as p4pcal's


def calibrate_once(corners, outdir):
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    start = time.monotonic()
    done = subprocess.run(["mrcal-calibrate-cameras", "--corners-cache", corners, "--lensmodel", LENSMODEL,
                           "--focal", "4000", "--object-spacing", "30", "--object-width-n", "10",
                           "--object-height-n", "10", "--imagersize", "6016", "4016", "--skip-outlier-rejection",
                           "--outdir", outdir, "*frame*.png"], capture_output=True, text=True, cwd=outdir)
    wall = time.monotonic() - start
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    if done.returncode != 0:
        sys.exit("mrcal-calibrate-cameras failed: " + done.stderr.strip().splitlines()[-1])
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    return wall, cpu, after.ru_maxrss / 1024.0


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("splined_bench")
    parser.add_argument("out")
    parser.add_argument("--repetitions", type=int, default=3)
    args = parser.parse_args()
    if shutil.which("mrcal-calibrate-cameras") is None:
        json.dump({"skipped": "mrcal-calibrate-cameras is not installed"}, open(args.out, "w"))
        return
    import mrcal
    with tempfile.TemporaryDirectory() as work:
        corners = os.path.join(work, "corners.vnl")
        subprocess.run([args.splined_bench, "--write_corners=" + corners], check=True)
        runs = [calibrate_once(corners, work) for _ in range(args.repetitions)]
        model = mrcal.cameramodel(os.path.join(work, "camera-0.cameramodel"))
        inputs = model.optimization_inputs()
        rms = pixel_rms(inputs)
        start = time.monotonic()
        cpu_start = time.process_time()
        mrcal.optimize(**inputs)
        resolve_wall, resolve_cpu = time.monotonic() - start, time.process_time() - cpu_start
    result = {
        "mrcal_version": getattr(mrcal, "__version__", "2.2"),
        "repetitions": args.repetitions,
        "calibrate_wall_s": [r[0] for r in runs],
        "calibrate_cpu_s": [r[1] for r in runs],
        "calibrate_wall_median_s": statistics.median(r[0] for r in runs),
        "calibrate_cpu_median_s": statistics.median(r[1] for r in runs),
        "peak_rss_mb": max(r[2] for r in runs),
        "resolve_wall_s": resolve_wall,
        "resolve_cpu_s": resolve_cpu,
        "rms_px": rms,
    }
    tmp = args.out + ".tmp"
    with open(tmp, "w") as f:
        json.dump(result, f, indent=1)
    os.replace(tmp, args.out)


if __name__ == "__main__":
    main()
