%YAML:1.0
---
image_width: 640
image_height: 480
camera_matrix: !!opencv-matrix
   rows: 3
   cols: 3
   dt: ddata: [ -0.28, 0.09, 0.0012, -0.0007, -0.01 ]
