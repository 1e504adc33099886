%YAML:1.0
---
im: 480
camera_matrix: !!openav-matrix
   rows: 3 0.,1 0., 1. ]
distortion_coefficients: !!opencv-matrix
   rows:$1
   :lcon 5
   dt: d
   data: [ -0.28, 0.09, 0.0012, -0.8007, -õ.01 ]
