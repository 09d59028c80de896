# SPDX-License-Identifier: Apache-2.0
"""budget, simulate and designs against the C++ tool's CSV."""
import numpy as np
import pytest

import p4pcal
from conftest import SOURCE_DIR, assert_rows_equal, read_csv, run_cli

SEED_DESIGN = str(SOURCE_DIR / "data" / "zhu2018_table1.yaml")


def test_seed_design_is_the_shipped_file():
    built_in, shipped = p4pcal.seed_design(), p4pcal.load_design(SEED_DESIGN)
    np.testing.assert_array_equal(built_in.attitudes_deg, shipped.attitudes_deg)
    np.testing.assert_array_equal(built_in.translation_mm, shipped.translation_mm)
    assert built_in.estimators == shipped.estimators
    assert len(built_in.target) == 4
    # Table 2's attitudes (deg, back from radians: to rounding), azimuth +-30 among them.
    assert built_in.attitudes_deg.shape == (9, 3)
    assert np.isclose(built_in.attitudes_deg[:, 0], 30, rtol=0, atol=1e-12).sum() == 2


def test_budget_rows_are_the_tools_csv(tmp_path):
    csv_path = tmp_path / "budget.csv"
    run_cli("budget", "--quiet", "--csv", csv_path)
    header, cli_rows = read_csv(csv_path)
    assert_rows_equal(p4pcal.budget(p4pcal.seed_design()), header, cli_rows)


def test_budget_estimators_override_the_design(tmp_path):
    csv_path = tmp_path / "budget.csv"
    run_cli("budget", "--quiet", "--estimators", "refined", "--config", SEED_DESIGN, "--csv", csv_path)
    header, cli_rows = read_csv(csv_path)
    rows = p4pcal.budget(p4pcal.load_design(SEED_DESIGN), estimators=["refined"])
    assert {r.estimator for r in rows} == {"refined"}
    assert_rows_equal(rows, header, cli_rows)
    again = p4pcal.budget(p4pcal.seed_design(), estimators="refined")
    assert [r.to_dict() for r in again] == [r.to_dict() for r in rows]


def test_simulate_rows_are_the_tools_csv(tmp_path):
    csv_path = tmp_path / "simulate.csv"
    run_cli("simulate", "--trials", 300, "--seed", 7, "--threads", 2, "--estimators", "closed_form",
            "--csv", csv_path)
    header, cli_rows = read_csv(csv_path)
    rows = p4pcal.simulate(p4pcal.seed_design(), trials=300, seed=7, threads=1, estimators="closed_form")
    # The same seed gives the same numbers at any thread count (simulate.h): equal to the last bit.
    assert_rows_equal(rows, header, cli_rows)


def test_pandas_takes_budget_and_simulate_rows():
    pandas = pytest.importorskip("pandas")
    frame = pandas.DataFrame(p4pcal.budget(p4pcal.seed_design(), as_columns=True))
    assert frame.equals(pandas.DataFrame(p4pcal.columns(p4pcal.budget(p4pcal.seed_design()))))
    assert frame["first_order"].dtype == np.float64
    image_noise = frame[(frame.source == "image_noise") & (frame.quantity == "azimuth")]
    assert (image_noise.first_order > 0).all()


def test_design_errors_name_the_file_and_key(tmp_path):
    with pytest.raises(p4pcal.Error, match="nowhere.yaml"):
        p4pcal.load_design(str(tmp_path / "nowhere.yaml"))
    bad = tmp_path / "bad.yaml"
    bad.write_text(open(SEED_DESIGN).read().replace("focal_length_mm", "focal_length_in"))
    with pytest.raises(p4pcal.Error, match="bad.yaml: camera"):
        p4pcal.load_design(str(bad))
    with pytest.raises(p4pcal.Error, match="unknown"):
        p4pcal.budget(p4pcal.seed_design(), estimators="best")
    with pytest.raises(p4pcal.Error, match="trials"):
        p4pcal.simulate(p4pcal.seed_design(), trials=1)
    with pytest.raises(p4pcal.Error, match="noise"):
        p4pcal.simulate(p4pcal.seed_design(), noise_model="pink")


WIDE_DESIGN = """camera: {fx_px: 1000, fy_px: 1000, principal_point_px: [499.5, 399.5], resolution_px: [1000, 800]}
target: {type: checkerboard, cols: 11, rows: 8, pitch_mm: 50}
nominal: {translation_mm: [310, 20, 1000], attitudes_deg: [[0, 0, 0]]}
errors: {image_noise_px: 0.3}
estimators: [refined]
"""


def test_visibility_of_a_board_larger_than_the_view(tmp_path):
    path = tmp_path / "wide.yaml"
    path.write_text(WIDE_DESIGN)
    design = p4pcal.load_design(str(path))
    assert design.visibility == "all"
    with pytest.raises(p4pcal.Error, match=r"target point 10 \(id 9\) images at"):
        p4pcal.budget(design)
    csv_path = tmp_path / "budget.csv"
    run_cli("budget", "--quiet", "--config", path, "--visibility", "in_image", "--csv", csv_path)
    header, cli_rows = read_csv(csv_path)
    rows = p4pcal.budget(design, visibility="in_image")
    assert_rows_equal(rows, header, cli_rows)
    # u = X + 310 + 499.5 px <= 999.5: 9 of the 11 columns, all 8 rows.
    assert {r.n_points for r in rows} == {72}
    simulated = p4pcal.simulate(design, trials=200, visibility="points:0-3,11-14")
    assert {r.n_points for r in simulated} == {8}
    with pytest.raises(p4pcal.Error, match="visibility: .sometimes."):
        p4pcal.budget(design, visibility="sometimes")


def test_simulate_keywords_are_its_table():
    # Issue 32: trials, seed and noise_model go through SimulateOptionFields, as the CLI's flags do:
    # the same message for the same bad value, and a seed past a C++ int (2^31 - 1) taken by both.
    with pytest.raises(ValueError) as error:
        p4pcal.simulate(p4pcal.seed_design(), trials=1)
    code, _, stderr = run_cli("simulate", "--trials", "1", check=False)
    assert code == 2 and stderr.strip() == f"p4pcal simulate: {error.value}"
    assert str(error.value) == "trials: expected a whole number from 2 to 100000000, got 1"
    big = 2 ** 40 + 1
    rows = p4pcal.simulate(p4pcal.seed_design(), trials=2, seed=big, estimators="paper", as_columns=True)
    code, _, _ = run_cli("simulate", "--trials", "2", "--seed", str(big), "--estimators", "paper", check=False)
    assert code == 0 and len(rows["mc_rms_over_predicted"]) > 0

