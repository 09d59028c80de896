camera: {fx_px: 1000, fy_px: 1000, principal_point_px: [499.5, 399.5], resolution_px: [1000, 800]}
target: {type: checkerboard, cols: 11, rows: 8, pitch_mm: 50}
nominal: {translation_mm: [310, 20, 1000], attitudes_deg: [[0, 0, 0]]}
visibility: points:0-8,11-19,22-30
errors: {image_noise_px: 0.3}
