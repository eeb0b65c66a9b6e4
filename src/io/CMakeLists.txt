# Formats in and out; OpenCV only for FileStorage (camera YAML), kept private.
flyloc_module(NAME io PUBLIC_DEPS flyloc::pipeline flyloc::sim flyloc::geodesy
              PRIVATE_DEPS opencv_core opencv_imgproc opencv_imgcodecs opencv_videoio
              nlohmann_json::nlohmann_json fmt::fmt)
