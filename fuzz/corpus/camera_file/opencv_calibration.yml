%YAML:1.0
---
calibration_time: "Thu Mar  7 10:00:00 2024"
nframes: 25
image_width: 1920
image_height: 1080
board_width: 9
board_height: 6
square_size: 2.5000000372529030e-02
flags: 0
camera_matrix: !!opencv-matrix
   rows: 3
   cols: 3
   dt: d
   data: [ 1.4025000000000000e+03, 0., 9.6125000000000000e+02, 0.,
       1.3987500000000000e+03, 5.3850000000000000e+02, 0., 0., 1. ]
distortion_coefficients: !!opencv-matrix
   rows: 5
   cols: 1
   dt: d
   data: [ -1.2500000000000000e-01, 6.2500000000000000e-02,
       1.0000000000000000e-03, -5.0000000000000001e-04,
       -1.5625000000000000e-02 ]
avg_reprojection_error: 3.1000000000000000e-01
per_view_reprojection_errors: !!opencv-matrix
   rows: 3
   cols: 1
   dt: f
   data: [ 3.00000012e-01, 3.19999993e-01, 2.89999992e-01 ]
