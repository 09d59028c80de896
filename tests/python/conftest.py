# SPDX-License-Identifier: Apache-2.0
"""Shared fixtures: the source tree, the p4pcal binary (the C++ results the bindings are checked
against) and the real chessboard set in data/. ctest sets P4PCAL_SOURCE_DIR, P4PCAL_BINARY and
PYTHONPATH (python/CMakeLists.txt)."""
import csv
import io
import os
import pathlib
import re
import subprocess

import pytest

SOURCE_DIR = pathlib.Path(os.environ.get("P4PCAL_SOURCE_DIR", pathlib.Path(__file__).resolve().parents[2]))
BINARY = os.environ.get("P4PCAL_BINARY", "p4pcal")
CHESSBOARD = SOURCE_DIR / "data" / "opencv-chessboard-9x6-left"
TARGET_SPEC = "checkerboard:9x6:25"


# calibrate's exit status on the chessboard set: 5, not usable yet (every file written). Its opencv5
# model leaves a pattern fixed in the image whose offset in the top-right corner is 6 times the
# projection uncertainty there (tests/test_cli.h says the numbers).
CHESSBOARD_EXIT = 5


def run_cli(*args, check=True, expect=0):
    """Runs the p4pcal tool; returns (exit code, stdout, stderr). With check, an exit other than expect fails."""
    done = subprocess.run([BINARY, *map(str, args)], capture_output=True, text=True)
    if check and done.returncode != expect:
        raise AssertionError(f"p4pcal {' '.join(map(str, args))} exited {done.returncode}: {done.stderr}")
    return done.returncode, done.stdout, done.stderr


def assert_fields_are_flags(options, command):
    """Each field of an options class (p4pcal.CalibrateOptions, ...) is a documented property and a
    flag of `p4pcal COMMAND`: its name without the unit, '-' for '_' (base/option_fields.h)."""
    _, cli_help, _ = run_cli(command, "--help")
    for name in options.to_dict():
        assert getattr(type(options), name).__doc__, name
        assert "--" + re.sub(r"_(px|mm|deg|percent)$", "", name).replace("_", "-") in cli_help, name


def same_refusal(python_call, *cli_args):
    """The ValueError text of python_call(), which `p4pcal CLI_ARGS...` must print as its one line of
    stderr with exit 2: the same message for the same bad option."""
    with pytest.raises(ValueError) as python_error:
        python_call()
    code, _, stderr = run_cli(*cli_args, check=False)
    assert code == 2 and stderr.strip() == f"p4pcal {cli_args[0]}: {python_error.value}"
    return str(python_error.value)


def read_csv(path):
    """(header, rows as dicts of strings) of a CSV the tool wrote."""
    text = pathlib.Path(path).read_text()
    reader = csv.DictReader(io.StringIO(text))
    return reader.fieldnames, list(reader)


def same_cell(value, text):
    """Whether a binding's row value is the CSV cell `text` (numbers to the last bit: both come from
    the same double printed in its shortest round-trip form)."""
    if text == "":
        return value is None or value == ""
    if isinstance(value, bool):
        return text == ("true" if value else "false")
    if isinstance(value, (int, float)):
        return float(text) == float(value)
    return value == text


def assert_rows_equal(rows, header, cli_rows):
    """Bound rows (to_dict(): the CSV's columns) against the tool's CSV, cell for cell."""
    assert len(rows) == len(cli_rows)
    for bound, cli_row in zip(rows, cli_rows):
        row = bound.to_dict()
        assert list(row.keys()) == header
        for key in header:
            assert same_cell(row[key], cli_row[key]), (key, row[key], cli_row[key])


@pytest.fixture(scope="session")
def camera():
    """The real set's camera file (OpenCV's calibration of it)."""
    import p4pcal
    return p4pcal.load_camera(str(CHESSBOARD / "camera.yaml"))


@pytest.fixture(scope="session")
def target():
    import p4pcal
    return p4pcal.target(TARGET_SPEC)


@pytest.fixture(scope="session")
def chessboard_images():
    return sorted(str(p) for p in CHESSBOARD.glob("left*.jpg"))
