# Formats in and out; OpenCV only for FileStorage (camera YAML) and videos, kept private. io reads
# and writes the plain records of core; sim only for the scenario file (scenario_json.hpp), and
# estimation privately for the names of its losses.
flyloc_module(NAME io PUBLIC_DEPS flyloc::core flyloc::geodesy flyloc::sim
              PRIVATE_DEPS flyloc::estimation opencv_core opencv_imgproc opencv_imgcodecs opencv_videoio
              nlohmann_json::nlohmann_json fmt::fmt)
