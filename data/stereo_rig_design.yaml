# A stereo rig's design (docs/rig.md, "A rig's precision before it is built"): two 1280 x 960
# cameras with 5.5 mm lenses on 5.5 um pixels (f = 1000 px), the second 200 mm to the right of the
# first, calibrated to 0.3 px principal points, 0.05 % focal lengths and 0.01 deg / 0.05 mm poses,
# measuring points 1 and 1.5 m away at 0.3 px image noise. `p4pcal budget --config` gives each
# working point's 1-sigma per source, `simulate` checks it by Monte Carlo, and `design --vary
# rig.baseline_mm=50:600:10 --required-point-sigma-mm 4` finds the smallest baseline that meets
# 4 mm at every working point (360 mm: the 1.5 m point's depth binds). The target, nominal pose and estimators are the attitude budget's (a calibration view).
description: a stereo pair, f = 1000 px, 200 mm baseline, points at 1 and 1.5 m
camera:
  focal_length_mm: 5.5
  pixel_size_um: [5.5, 5.5]
  principal_point_px: [640, 480]
  resolution_px: [1280, 960]
  distortion: [0, 0, 0, 0, 0]
target:
  type: checkerboard
  cols: 9
  rows: 6
  pitch_mm: 30
nominal:
  translation_mm: [0, 0, 1000]
  attitudes_deg:
    - [0, 0, 0]
errors:
  image_noise_px: 0.3
  principal_point_px: [0.3, 0.3]
  focal_length_percent: 0.05
rig:
  baseline_mm: 200
  toe_in_deg: 0
  points_mm: [[0, 0, 1000], [100, 50, 1000], [0, 0, 1500]]
  calibration:
    rotation_deg: 0.01
    translation_mm: 0.05
