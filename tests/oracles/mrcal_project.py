# SPDX-License-Identifier: Apache-2.0
"""mrcal as an oracle for the C++ tests: reads a lens model and points, prints mrcal's projections.

stdin: the lensmodel name on the first line, its intrinsics on the second (space-separated), then one
camera-frame point "x y z" per line. stdout: "qx qy" per point (17 digits), then with --unproject the
unit bearings of those pixels by mrcal.unproject ("x y z"). Exit 77 where mrcal is not installed.
"""
import sys

try:
    import mrcal
    import numpy as np
except ImportError:
    sys.exit(77)

lines = sys.stdin.read().split("\n")
lensmodel = lines[0].strip()
intrinsics = np.array([float(v) for v in lines[1].split()])
points = np.array([[float(v) for v in line.split()] for line in lines[2:] if line.strip()])
q = mrcal.project(points, lensmodel, intrinsics)
for row in q:
    print("%.17g %.17g" % tuple(row))
if "--unproject" in sys.argv:
    v = mrcal.unproject(q, lensmodel, intrinsics, normalize=True)
    for row in v:
        print("%.17g %.17g %.17g" % tuple(row))
