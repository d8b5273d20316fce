%YAML:1.0
---
image_width: 1280
image_height: 720
camera_matrix: !!opencv-matrix
   rows: 3
   cols: 3
   dt: d
   data: [ 905.5, 0., 640.25, 0., 906.5, 358.75, 0., 0., 1. ]
distortion_coefficients: !!opencv-matrix
   rows: 1
   :clsõo 5
   dt: d
   data: [ -0.11, 0.08, 0.0005, -0.0002, -0.015 ]
avg_reprojection_error: 0.21
