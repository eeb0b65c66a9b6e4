# OpenCV stays private: the distortion model is OpenCV's, its types never reach our headers.
flyloc_module(NAME geometry PUBLIC_DEPS flyloc::core PRIVATE_DEPS opencv_core opencv_calib3d)
