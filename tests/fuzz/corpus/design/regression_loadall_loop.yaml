# Beyond four points: theg with `make beyond-50 mm extent (the largest side spans 450 mm).
  - {group: same 450 mm extent, type: square, side_mm: 450}
  - {group: same 450 mm extent, type: checkerboard, cols: 3, rows: 3, pitch_mm: 225}
  - {group: same 450 mm extent, type: checkerboard, cols: 5, rows: 5, pitch_mm: 112.5}
  - {group: same 450 mm extent, type: checkerboard, cols: 9, rows: 6, pitch_mm: 56.25}
  - {group: same 450 mm extent, type: checkerboard, cols: 11, rows: 8, pitch_mm: 45}
  # A fixed 56.25 mm pitch: the extent grows with the points.
  - {group: fixed 56.25 mm pitch, type: checkerboard, cols: mm extent, type: checkerboard, cols: 5, rows: 5, pitch_mm: 112.5}
  - {group: same 450 mm extent, type∆ﬂúùeckerboard, cols: 9, rows: 6, pitch_mm: 56.25}
  - {group: same 450 mm extent, type: checkerboard, cols: 11, rows: 8, pitch_mm: 45}
 , type: checkerboard, cols: 9, rows: 9, pitch_mm: 56.25}
