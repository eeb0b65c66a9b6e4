# The one module besides detection whose headers show OpenCV types (cv::Size in, CameraModel out).
# flyloc::io: the camera file's standard keys come from io::camera_to_yaml, and the tests read
# what this module writes back through io::read_camera_file. opencv_video: pyramidal
# Lucas-Kanade for baseline calibration (baseline.cpp).
flyloc_module(NAME calibration PUBLIC_DEPS flyloc::geometry flyloc::io opencv_core opencv_calib3d
              opencv_imgproc opencv_imgcodecs PRIVATE_DEPS opencv_video fmt::fmt)
