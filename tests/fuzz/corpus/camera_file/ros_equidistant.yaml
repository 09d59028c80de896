image_width: 960
image_height: 600
camera_name: fisheye
camera_matrix:
  rows: 3
  cols: 3
  data: [227.43799999999999, 0, 471.41199999999998, 0, 226.608, 305.75700000000001, 0, 0, 1]
distortion_model: equidistant
distortion_coefficients:
  rows: 1
  cols: 4
  data: [0.02538, -0.025530000000000001, 0.0223, -0.0079699999999999997]
rectification_matrix:
  rows: 3
  cols: 3
  data: [1, 0, 0, 0, 1, 0, 0, 0, 1]
projection_matrix:
  rows: 3
  cols: 4
  data: [227.43799999999999, 0, 471.41199999999998, 0, 0, 226.608, 305.75700000000001, 0, 0, 0, 1, 0]
