# The one module besides calibration whose headers show OpenCV types (cv::Mat in, boxes out).
flyloc_module(NAME detection PUBLIC_DEPS flyloc::core opencv_core opencv_imgproc opencv_objdetect
              opencv_dnn PRIVATE_DEPS fmt::fmt)
