# The seed's system design: Zhu et al., "Analysis of Attitude Calibration Precision of P4P
# Camera", Acta Optica Sinica 38(11) 1115005 (2018), Tables 1 and 2, with the nine attitudes
# of its Table 3. This file is built into `p4pcal budget` as its default design.
#
# Table 2 prints the focal length error as "91", which is unreadable (no unit, and 91 of
# anything is implausible against the other rows); 1 % is used here. With this error model a
# focal length error moves every point radially, so it does not change the attitude to first
# order at these poses (Table 3 prints 0), whatever its size.
description: Zhu et al. 2018, Tables 1-3 (450 mm square, f = 35 mm, 4096 x 4096)
camera:
  focal_length_mm: 35
  pixel_size_um: [5.5, 5.5]
  principal_point_px: [1024.5, 1024.5]
  resolution_px: [4096, 4096]
  distortion: [0, 0, 0, 0, 0]
target:
  type: square
  side_mm: 450
nominal:
  translation_mm: [100, 100, 2000]
  attitudes_deg:        # [azimuth A_Z, pitch A_X, roll A_Y], the columns of Table 3
    - [0, 0, 0]
    - [5, 3, 3]
    - [5, -3, 3]
    - [-5, 3, -3]
    - [-5, -3, -3]
    - [30, 5, 5]
    - [30, -5, 5]
    - [-30, 5, -5]
    - [-30, -5, -5]
errors:
  image_noise_px: 1e10
  distortion_percent: 0.1
  principal_point_px: [10, 10]
  focal_length_percent: 1
  target_points_mm: 0.1
estimators: [paper, closed_form]
