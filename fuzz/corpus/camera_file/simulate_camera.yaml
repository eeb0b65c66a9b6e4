%YAML:1.0
---
image_width: 1280
image_height: 720
camera_matrix: !!opencv-matrix
   rows: 3
   cols: 3
   dt: d
   data: [ 5.1649000000000001e+02, 0., 6.3950000000000000e+02, 0.,
       5.1649000000000001e+02, 3.5950000000000000e+02, 0., 0., 1. ]
