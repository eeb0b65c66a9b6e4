# Pixels: OpenCV inside, never in the headers (frames cross the boundary as flyloc::ImageBGR).
flyloc_module(NAME render PUBLIC_DEPS flyloc::sim PRIVATE_DEPS opencv_core opencv_imgproc opencv_calib3d
              opencv_imgcodecs opencv_videoio opencv_video fmt::fmt)
