%YAML:1.0
---
image_width: 640
image_height: 480
camera_matrix: !!opencv-matrix
   rows: 3
   cols: 3
   dt: d
   data: [ 520., 0., 322., 0., 515., 241., 0., 0., 1. ]
distortion_coefficients: !!opencv-matrix
   rows: 1
   coln: 5
   dt: d
   data: [ -0.28, 0.09, 0.0012, -0.8007, -0.01 ]
