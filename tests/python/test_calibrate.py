# SPDX-License-Identifier: Apache-2.0
"""calibrate against the C++ tool on the real chessboard set, and the calibrated camera carried on."""
import cv2
import numpy as np
import pytest

import p4pcal
from conftest import CHESSBOARD_EXIT, TARGET_SPEC, assert_fields_are_flags, assert_rows_equal, read_csv, run_cli, same_refusal


@pytest.fixture(scope="module")
def calibration(target, chessboard_images):
    # One thread, as the tool's default: the same sums in the same order, so the same numbers.
    return p4pcal.calibrate(target, chessboard_images, threads=1)


@pytest.fixture(scope="module")
def cli_calibration(tmp_path_factory, chessboard_images):
    out = tmp_path_factory.mktemp("calibrate")
    run_cli("calibrate", "--target", TARGET_SPEC, "--output", out / "camera.yaml", "--csv", out / "views.csv",
            "--quiet", *chessboard_images, expect=CHESSBOARD_EXIT)
    return out


def test_calibration_is_the_tools(calibration, cli_calibration):
    fs = cv2.FileStorage(str(cli_calibration / "camera.yaml"), cv2.FILE_STORAGE_READ)
    # One solve on the same corners: the same numbers to the file's precision (17 digits).
    np.testing.assert_allclose(calibration.camera.K, fs.getNode("camera_matrix").mat(), rtol=1e-12)
    np.testing.assert_allclose(calibration.camera.dist, fs.getNode("distortion_coefficients").mat().ravel(),
                               rtol=1e-10, atol=1e-15)
    names = [fs.getNode("intrinsics_names").at(i).string() for i in range(fs.getNode("intrinsics_names").size())]
    assert calibration.intrinsics_names == names
    std_dev = fs.getNode("intrinsics_std_dev").mat().ravel()
    np.testing.assert_allclose([calibration.intrinsics_std_dev[n] for n in names], std_dev, rtol=1e-10)
    # cv::FileStorage prints 16 significant digits: compared as correlations to 1e-14.
    covariance, cli_covariance = calibration.intrinsics_covariance, fs.getNode("intrinsics_covariance").mat()
    scale = np.sqrt(np.outer(np.diag(cli_covariance), np.diag(cli_covariance)))
    assert np.all(np.abs(covariance - cli_covariance) <= 1e-14 * scale)
    assert calibration.rms_px == pytest.approx(fs.getNode("avg_reprojection_error").real(), rel=1e-12)
    header, cli_rows = read_csv(cli_calibration / "views.csv")
    assert_rows_equal(calibration.views, header, cli_rows)


def test_calibration_from_given_views_is_the_same(target, calibration, chessboard_images):
    views = [p4pcal.detect(cv2.imread(p), target) for p in chessboard_images]
    views[3] = None  # a view without detection is listed and left out
    from_views = p4pcal.calibrate(target, views=views, image_size=(640, 480))
    assert [v.status for v in from_views.views].count("not_found") == 1
    # One view fewer: the same camera within its standard deviation, not to the bit.
    for name, value in calibration.intrinsics.items():
        assert abs(from_views.intrinsics[name] - value) < 2 * calibration.intrinsics_std_dev[name], name


def test_calibrated_camera_carries_its_covariance_into_poses(target, calibration, chessboard_images, tmp_path):
    path = tmp_path / "camera.yaml"
    calibration.camera.save(str(path))
    camera = p4pcal.load_camera(str(path))
    assert camera.intrinsics_names == calibration.intrinsics_names
    np.testing.assert_allclose(camera.intrinsics_covariance, calibration.intrinsics_covariance, rtol=1e-12)
    pixels = p4pcal.detect(cv2.imread(chessboard_images[0]), target)
    pose = p4pcal.estimate_pose(camera, target, pixels)
    np.testing.assert_allclose(pose.covariance, pose.covariance_pixels + pose.covariance_intrinsics, rtol=1e-12)
    without = p4pcal.estimate_pose(camera, target, pixels, intrinsics_covariance=False)
    assert without.covariance_intrinsics is None
    np.testing.assert_allclose(without.covariance, pose.covariance_pixels, rtol=1e-12)
    # The budget takes the measured intrinsic errors from such a camera, as `budget --camera`, for a
    # design of its size (the seed's rig with a 640 x 480 sensor); another size is an error.
    design = tmp_path / "vga.yaml"
    design.write_text("camera:\n  focal_length_mm: 3.5\n  pixel_size_um: [5.5, 5.5]\n  principal_point_px: [320, 240]\n"
                      "  resolution_px: [640, 480]\ntarget:\n  type: square\n  side_mm: 450\n"
                      "nominal:\n  translation_mm: [100, 100, 2000]\n  attitudes_deg: [[0, 0, 0], [5, 3, 3]]\n")
    code, _, _ = run_cli("budget", "--quiet", "--config", design, "--camera", path, "--csv", tmp_path / "b.csv")
    header, cli_rows = read_csv(tmp_path / "b.csv")
    assert_rows_equal(p4pcal.budget(p4pcal.load_design(str(design)), camera=camera), header, cli_rows)
    with pytest.raises(p4pcal.Error, match="640 x 480 px camera, the design's is 4096 x 4096"):
        p4pcal.budget(p4pcal.seed_design(), camera=camera)


def test_projection_uncertainty_grids(calibration):
    grids = calibration.projection_uncertainty
    assert len(grids) == 2 and np.isinf(grids[1]["range_mm"])
    sigma = grids[0]["sigma_px"]
    assert sigma.shape == (24, 32) and np.nanmin(sigma) > 0


def test_bad_calibration_input_is_an_error(target, chessboard_images):
    with pytest.raises(p4pcal.Error, match="3"):
        p4pcal.calibrate(target, chessboard_images[:2])
    with pytest.raises(ValueError, match="exactly one"):
        p4pcal.calibrate(target)
    with pytest.raises(ValueError, match="image_size"):
        p4pcal.calibrate(target, views=[np.zeros((54, 2))] * 3)
    with pytest.raises(p4pcal.Error, match="model"):
        p4pcal.calibrate(target, chessboard_images, model="fishy")
    with pytest.raises(p4pcal.Error, match=r"^views\[1\]: .*54 points but 4"):
        p4pcal.calibrate(target, views=[np.zeros((54, 2)), np.zeros((4, 2))], image_size=(640, 480))


def test_views_that_do_not_determine_the_focal_length_raise_undetermined(target):
    # Issue 32: views parallel to the image plane (each a scaled, shifted, turned copy of the board)
    # cannot determine the focal length; that is its own error class (the CLI's exit 4), still an
    # InvalidInputError and a ValueError for code written before it.
    assert issubclass(p4pcal.UndeterminedError, p4pcal.InvalidInputError)
    xy = np.asarray(target.points_mm)[:, :2]
    views = []
    for k, (scale, turn) in enumerate([(1.2, 0.0), (1.0, 0.3), (1.5, -0.2), (1.1, 0.1), (1.3, -0.4)]):
        c, s = np.cos(turn), np.sin(turn)
        views.append(scale * xy @ np.array([[c, s], [-s, c]]) + [200 + 10 * k, 150 + 5 * k])
    with pytest.raises(p4pcal.UndeterminedError, match="^degenerate set of views"):
        p4pcal.calibrate(target, views=views, image_size=(640, 480), model="pinhole")


def test_calibration_carries_the_verdict(calibration, cli_calibration):
    # The same findings as the camera file's verdict section, which the tool wrote from the same solve.
    fs = cv2.FileStorage(str(cli_calibration / "camera.yaml"), cv2.FILE_STORAGE_READ)
    node = fs.getNode("verdict").getNode("findings")
    written = [(node.at(i).getNode("check").string(), node.at(i).getNode("severity").string()) for i in range(node.size())]
    assert [(f.check, f.severity) for f in calibration.verdict] == written
    assert calibration.verdict_severity == fs.getNode("verdict").getNode("severity").string()
    assert calibration.verdict_headline.startswith("not usable yet: the projection uncertainty")
    for finding in calibration.verdict:
        assert set(finding.to_dict()) == {"check", "severity", "figure", "threshold", "unit", "option", "summary", "action"}
        assert finding.severity in ("ok", "warning", "failure")
        assert (finding.action == "") == (finding.severity == "ok")


def test_max_uncertainty_fails_the_verdict(target, chessboard_images):
    strict = p4pcal.calibrate(target, chessboard_images, max_uncertainty_px=1.0)
    assert strict.verdict_severity == "failure"
    failed = [f for f in strict.verdict if f.severity == "failure"]
    # The requirement, and the residual pattern beyond the uncertainty that fails the set anyway.
    assert [f.check for f in failed] == ["projection_uncertainty", "residual_pattern"]
    assert failed[0].threshold == 1.0 and failed[0].figure > 1.0


def test_diff_of_two_halves_and_of_a_changed_focal_length(target, chessboard_images, calibration):
    odd = p4pcal.calibrate(target, chessboard_images[0::2])
    even = p4pcal.calibrate(target, chessboard_images[1::2])
    d = p4pcal.diff(odd.camera, even.camera, range_mm=300)
    assert d["with_uncertainty"] and d["consistent"], d["summary"]
    assert [m["range_mm"] for m in d["maps"]] == [300, float("inf")]
    assert d["maps"][0]["dx_px"].shape == (24, 32)
    K = calibration.camera.K.copy()
    K[0, 0] *= 1.005
    longer = p4pcal.Camera.from_opencv(K, calibration.camera.dist, (640, 480))
    d = p4pcal.diff(calibration.camera, longer)
    # `longer` has no covariance: the calibration's alone judges, and 0.5 % of fx is far beyond it.
    assert d["with_uncertainty"] and d["consistent"] is False and "A's uncertainty alone is used" in d["summary"]
    # The focal length's 0.5 % at the left edge: 0.005 * cx.
    assert abs(d["maps"][0]["max_px"] - 0.005 * K[0, 2]) < 0.3


def test_calibrate_options_are_one_table_with_the_cli(target, chessboard_images, tmp_path):
    # Issue 32: calibrate's options were spoken in three dialects (fixed / --fix / fix, pixel_sigma_px /
    # pixel_sigma). Now one table: each field is a CalibrateOptions property, a keyword of calibrate,
    # and the CLI flag of its name without the unit; the same bad value gives the same message.
    options = p4pcal.CalibrateOptions()
    fields = options.to_dict()
    assert {"pixel_sigma_px", "working_range_mm", "keep_duplicates", "fix", "outlier_sigma"} <= set(fields)
    assert_fields_are_flags(options, "calibrate")
    message = same_refusal(lambda: p4pcal.calibrate(target, chessboard_images, outlier_sigma=0.5),
                           "calibrate", "--target", TARGET_SPEC, "--images", *chessboard_images,
                           "--outlier-sigma", "0.5", "--output", tmp_path / "c.yaml")
    assert message == "outlier_sigma: expected a finite number >= 1 of sigmas, or 0 (off), got 0.5"
    held = p4pcal.CalibrateOptions(model="pinhole", fix=["cx", "cy"], pixel_sigma_px=None)
    assert held.fix == "cx,cy" and held.model == "pinhole" and held.pixel_sigma_px == 0
    assert repr(held) == "<p4pcal.CalibrateOptions model=pinhole fix=cx,cy>"
    with pytest.raises(TypeError, match="calibrate\\(\\) got an unexpected keyword argument 'pixel_sigma_pxx'"):
        p4pcal.calibrate(target, chessboard_images, pixel_sigma_pxx=0.3)
    with pytest.raises(TypeError, match="^keep_duplicates: expected True or False, got int"):
        p4pcal.CalibrateOptions(keep_duplicates=1)
    with pytest.warns(DeprecationWarning, match="pixel_sigma is now pixel_sigma_px"):
        assert p4pcal.CalibrateOptions(pixel_sigma=0.3).pixel_sigma_px == 0.3
    with pytest.raises(ValueError, match="^max_iterations: expected 1 to 100000 iterations, got 0"):
        held.max_iterations = 0
    assert held.max_iterations == 200  # a refused value leaves the options as they were
    with pytest.raises(ValueError, match="^max_iterations: expected 1 to 100000 iterations, got "):
        held.max_iterations = 2 ** 40  # beyond a C int: the range's error, not an overflow


def test_verdict_options_are_one_table_with_the_cli(target, chessboard_images, tmp_path):
    # Issue 32: the verdict's thresholds were shares in the library, percents at the CLI, and only
    # max_uncertainty_px reached Python. Now VerdictOptions' table makes calibrate's flags and
    # Python's keywords alike, percent in the names, with the same message for the same bad value.
    fields = p4pcal.VerdictOptions().to_dict()
    assert fields["max_relative_sigma_percent"] == 5 and fields["max_uncertain_share_percent"] == 50
    assert_fields_are_flags(p4pcal.VerdictOptions(), "calibrate")
    message = same_refusal(lambda: p4pcal.calibrate(target, chessboard_images, significance=0.7),
                           "calibrate", "--target", TARGET_SPEC, "--images", *chessboard_images,
                           "--significance", "0.7", "--output", tmp_path / "c.yaml")
    assert message == "significance: expected a level above 0 and below 0.5, got 0.7"
    # A list field takes a sequence of str, another text field a str only (model=["pinhole"] was
    # joined into "pinhole" before, and ["a", "b"] into a model named "a,b").
    assert p4pcal.CalibrateOptions(fix=("cx", "cy")).fix == "cx,cy"
    with pytest.raises(TypeError, match="^model: expected a str, got list"):
        p4pcal.CalibrateOptions(model=["pinhole"])
    # A keyword of either table: unknown names list both.
    with pytest.raises(TypeError, match="its options: model, .*max_uncertainty_px, .*skip_cross_validation"):
        p4pcal.calibrate(target, chessboard_images, significant=0.1)
    # The verdict's options reach the verdict: without the halves there is no cross_validation finding.
    quick = p4pcal.calibrate(target, chessboard_images[:8], verdict=p4pcal.VerdictOptions(skip_cross_validation=True))
    assert "cross_validation" not in [f.check for f in quick.verdict]
    both = p4pcal.calibrate(target, chessboard_images[:8])
    assert [f.check for f in both.verdict][-1] == "cross_validation"
