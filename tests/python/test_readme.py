# SPDX-License-Identifier: Apache-2.0
"""The README's Python example runs as written, from the source tree."""
import os
import re
import subprocess
import sys

from conftest import SOURCE_DIR


def test_readme_example_runs():
    readme = (SOURCE_DIR / "README.md").read_text()
    blocks = re.findall(r"```python\n(.*?)```", readme, re.S)
    assert len(blocks) == 1
    done = subprocess.run([sys.executable, "-c", blocks[0]], cwd=SOURCE_DIR, capture_output=True, text=True,
                          env=dict(os.environ))
    assert done.returncode == 0, done.stderr
    # It prints the attitude, its sigma, the translation and its sigma: numbers, on two lines; then the
    # calibration's verdict, the next view's expected objective and the diff of two calibrations, a
    # line each.
    lines = done.stdout.strip().splitlines()
    assert len(lines) == 5, lines
    assert lines[2].startswith("not usable yet: "), lines[2]  # the chessboard set's pattern (conftest.py)
    objective, unit = lines[3].split()
    assert float(objective) > 0 and unit == "px", lines[3]
    # The data set's camera.yaml is OpenCV's, without a covariance: p4pcal's uncertainty alone judges.
    assert lines[4].startswith(("True ", "False ")) and "A's uncertainty alone is used" in lines[4], lines[4]
