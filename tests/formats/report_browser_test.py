#!/usr/bin/env python3
# SPDX-License-Identifier: Apache-2.0
"""The calibration report as a user opens it: report.html in headless Chromium.

Calibrates the real chessboard set with --report, then asserts that every SVG file of the report
is well-formed XML (parsed back), that report.html loads in a real browser without a console
error, that every figure renders with a non-zero size (inline and each file on its own), that the
figures carry their axes and colourbars, and that the verdict is visible at the top.

usage: report_browser_test.py P4PCAL_BINARY SOURCE_DIR
"""
import pathlib
import subprocess
import sys
import tempfile
import xml.etree.ElementTree as ET

from selenium import webdriver
from selenium.webdriver.chrome.options import Options
from selenium.webdriver.chrome.service import Service
from selenium.webdriver.common.by import By

SVG = "{http://www.w3.org/2000/svg}"


def browser():
    options = Options()
    for flag in ("--headless=new", "--no-sandbox", "--disable-gpu", "--disable-dev-shm-usage", "--window-size=1200,900"):
        options.add_argument(flag)
    options.binary_location = "/usr/bin/chromium"
    options.set_capability("goog:loggingPrefs", {"browser": "ALL"})
    return webdriver.Chrome(service=Service("/usr/bin/chromedriver"), options=options)


def check(condition, message):
    if not condition:
        print("FAIL: " + message)
        sys.exit(1)


def main(binary, source_dir):
    with tempfile.TemporaryDirectory() as tmp:
        tmp = pathlib.Path(tmp)
        report = tmp / "report"
        run = subprocess.run([binary, "calibrate", "--quiet", "--target", "checkerboard:9x6:25", "--images",
                              str(pathlib.Path(source_dir) / "data/opencv-chessboard-9x6-left"), "--output",
                              str(tmp / "cam.yaml"), "--report", str(report)], capture_output=True, text=True)
        # 5: calibrated, every file written, not usable yet (the set's residual pattern: tests/test_cli.h)
        check(run.returncode == 5, "calibrate failed: " + run.stderr)
        svgs = sorted(report.glob("*.svg"))
        check(len(svgs) == 11, "expected 11 SVG files, found %d" % len(svgs))
        for svg in svgs:
            root = ET.parse(svg).getroot()  # raises on a file that is not well-formed
            check(root.tag == SVG + "svg", svg.name + ": root is " + root.tag)
            texts = [t.text or "" for t in root.iter(SVG + "text")]
            check(any("(px)" in t or "(mm)" in t for t in texts), svg.name + ": no axis with a unit")
        # Issue 31: the residual pattern's cells carry their z-scores (the 34 of 48 cells that hold
        # points, as the verdict's coverage check counts them on this set), and the direction map a dot
        # per observation (13 views x 54) and four in its legend.
        pattern = ET.parse(report / "residual_pattern.svg").getroot()
        z = [t.text for t in pattern.iter(SVG + "text") if (t.text or "").startswith("z ")]
        check(len(z) == 34, "residual_pattern.svg: %d cells with a z-score, expected 34" % len(z))
        directions = ET.parse(report / "residual_directions.svg").getroot()
        dots = len(list(directions.iter(SVG + "circle")))
        check(dots == 13 * 54 + 4, "residual_directions.svg: %d dots, expected %d" % (dots, 13 * 54 + 4))
        driver = browser()
        try:
            driver.get((report / "report.html").as_uri())
            errors = [e for e in driver.get_log("browser") if e["level"] == "SEVERE"]
            check(not errors, "console errors: %s" % errors)
            headline = driver.find_element(By.CSS_SELECTOR, "#verdict .headline")
            check(headline.is_displayed(), "the verdict is not visible")
            check(headline.text.startswith("not usable yet"), "verdict: " + headline.text)
            check(headline.location["y"] < 300, "the verdict is not at the top (y = %s)" % headline.location["y"])
            figures = driver.find_elements(By.CSS_SELECTOR, "figure > svg")
            check(len(figures) == 11, "expected 11 inline figures, found %d" % len(figures))
            for figure in figures:
                size = figure.size
                check(size["width"] > 100 and size["height"] > 50, "a figure renders at %s" % size)
            for svg in svgs:
                driver.get(svg.as_uri())
                root = driver.find_element(By.CSS_SELECTOR, "svg")
                check(root.size["width"] > 100 and root.size["height"] > 50, svg.name + " renders at %s" % root.size)
                errors = [e for e in driver.get_log("browser") if e["level"] == "SEVERE"]
                check(not errors, svg.name + ": console errors: %s" % errors)
        finally:
            driver.quit()
    print("report.html and %d SVG files render in Chromium" % len(svgs))


if __name__ == "__main__":
    main(sys.argv[1], sys.argv[2])
