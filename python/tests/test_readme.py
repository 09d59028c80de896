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
    # It prints the attitude, its sigma, the translation and its sigma: numbers, on two lines.
    assert len(done.stdout.strip().splitlines()) == 2
