%YAML:1.0
---
image_width: 4096
image_height: 4096
camera_matrix: !!opencv-matrix
   rows: 3
   cols: 3
   dt: d
   data: [ 6363.636363636364, 0., 1024.5, 0., 6363.636363636364, 1024.5, 0., 0., 1. ]
distortion_coefficients: !!opencv-matrix
   rows: 1
   cols: 5
   dt: d
   data: [ 0, 0, 0, 0, 0 ]
