%YAML:1.0
---
image_width: 2147483647
image_height: 480
camera_matrix: !!opencv-matrix
   rows: 3
   cols: 3
   dt: d
   data: [ 533.0365913975618, 0., 342.2761096765546, 0., 533.1361785034902, 234.04611358703974, 0., 0., 1. ]
distortion_coefficients: !!opencv-matrix
   rows: 1
   cols: 5
   dt: d
   data: [ -0.28484338936863207, 0.058324393443688435, 0.0010621658163096855, -5.4240765294914736e-05, 0.0916817772165014 ]
