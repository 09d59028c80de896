%YAML:1.0
---
image_width: 960
image_height: 600
camera_matrix: !!opencv-matrix
   rows: 3
   cols: 3
   dt: d
   data: [ 2.2743799999999999e+02, 0., 4.7141199999999998e+02, 0.,
       2.2660800000000000e+02, 3.0575700000000001e+02, 0., 0., 1. ]
distortion_coefficients: !!opencv-matrix
   rows: 1
   cols: 4
   dt: d
   data: [ 2.5380000000000000e-02, -2.5530000000000001e-02,
       2.2300000000000000e-02, -7.9699999999999997e-03 ]
model: kb4
