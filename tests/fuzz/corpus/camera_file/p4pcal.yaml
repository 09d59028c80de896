camera:
  focal_length_mm: 35
  pixel_size_um: [5.5, 5.5]
  principal_point_px: [1024.5, 1024.5]
  resolution_px: [4096, 4096]
