%YAML:1.0
---
image_width: 1280
image_height: 720
R_px: 516.49
