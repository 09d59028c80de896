image_width: 640
image_height: 480
camera_name: cam
camera_matrix:
  rows: 3
  cols: 3
  data: [533.03659105172062, 0, 342.27611101537633, 0, 533.13617814588235, 234.04611277553505, 0, 0, 1]
distortion_model: plumb_bob
distortion_coefficients:
  rows: 1
  cols: 5
  data: [-0.2848433801430027, 0.058324325403977528, 0.0010621657347275714, -5.424054780690123e-05, 0.091681903269288212]
rectification_matrix:
  rows: 3
  cols: 3
  data: [1, 0, 0, 0, 1, 0, 0, 0, 1]
projection_matrix:
  rows: 3
  cols: 4
  data: [533.03659105172062, 0, 342.27611101537633, 0, 0, 533.13617814588235, 234.04611277553505, 0, 0, 0, 1, 0]
