%YAML:1.0
---
image_width: 960
image_height: 600
camera_matrix: !!opencv-matrix
   rows: 3
   cols: 3
   dt: d
   data: [ 1.565e+02, 0., 4.7141199999999998e+02, 0.,
       1.562e+02, 3.0575700000000001e+02, 0., 0., 1. ]
distortion_coefficients: !!opencv-matrix
   rows: 1
   cols: 2
   dt: d
   data: [ -0.21, 0.56 ]
model: ds
