# Renders results (SVG, the HTML report); never runs a solver. eval only for its result struct
# (eval must never depend on report). OpenCV stays private: thumbnails only.
flyloc_module(NAME report PUBLIC_DEPS flyloc::pipeline flyloc::io flyloc::eval flyloc::mission
              PRIVATE_DEPS opencv_core opencv_imgproc opencv_imgcodecs fmt::fmt)
target_compile_definitions(flyloc_report PRIVATE FLYLOC_VERSION="${PROJECT_VERSION}")
