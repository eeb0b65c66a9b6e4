# The mission loop (include/flyloc/mission/mission.hpp, docs/mission.md): planner, observability
# advisor, safety, and the simulated camera (rendered frames or measurement-level detections).
flyloc_module(NAME mission PUBLIC_DEPS flyloc::vehicle flyloc::pipeline flyloc::sim
              PRIVATE_DEPS flyloc::estimation flyloc::render flyloc::detection fmt::fmt)
