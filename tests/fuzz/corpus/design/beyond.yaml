# Beyond four points: the seed's rig (Tables 1-2) with image noise only, at the seed's
# section 4.2 attitude, and targets of growing point count. Regenerates
# docs/beyond-four-points.md and .svg with `make beyond-four-points`.
description: attitude precision against the number of coplanar points
camera:
  focal_length_mm: 35
  pixel_size_um: [5.5, 5.5]
  principal_point_px: [1024.5, 1024.5]
  resolution_px: [4096, 4096]
target: {type: square, side_mm: 450}
nominal:
  translation_mm: [100, 100, 2000]
  attitudes_deg: [[30, 5, 5]]
errors:
  image_noise_px: 0.3
estimators: [paper, closed_form, refined]
alternative_targets:
  # The same 450 mm extent (the largest side spans 450 mm).
  - {group: same 450 mm extent, type: square, side_mm: 450}
  - {group: same 450 mm extent, type: checkerboard, cols: 3, rows: 3, pitch_mm: 225}
  - {group: same 450 mm extent, type: checkerboard, cols: 5, rows: 5, pitch_mm: 112.5}
  - {group: same 450 mm extent, type: checkerboard, cols: 9, rows: 6, pitch_mm: 56.25}
  - {group: same 450 mm extent, type: checkerboard, cols: 11, rows: 8, pitch_mm: 45}
  # A fixed 56.25 mm pitch: the extent grows with the points.
  - {group: fixed 56.25 mm pitch, type: checkerboard, cols: 2, rows: 2, pitch_mm: 56.25}
  - {group: fixed 56.25 mm pitch, type: checkerboard, cols: 3, rows: 3, pitch_mm: 56.25}
  - {group: fixed 56.25 mm pitch, type: checkerboard, cols: 5, rows: 5, pitch_mm: 56.25}
  - {group: fixed 56.25 mm pitch, type: checkerboard, cols: 9, rows: 9, pitch_mm: 56.25}
