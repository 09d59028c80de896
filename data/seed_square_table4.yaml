# The seed's 4-marker square (450 mm, section 4.3: circular markers, centroid method) seen by
# the Table 1 camera at the nine attitudes of Tables 3-4. Rendered into
# data/seed-square-table4/ by `make seed-square-data`; markers 40 mm.
description: Zhu et al. 2018 section 4.3 target at the Table 4 attitudes
camera:
  focal_length_mm: 35
  pixel_size_um: [5.5, 5.5]
  principal_point_px: [1024.5, 1024.5]
  resolution_px: [4096, 4096]
target: {type: square, side_mm: 450, marker_diameter_mm: 40}
nominal:
  translation_mm: [100, 100, 2000]
  attitudes_deg:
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
  image_noise_px: 0.3
