# Evaluations on the simulator and on labelled cases; the demo (rendered: render and detection).
flyloc_module(NAME eval PUBLIC_DEPS flyloc::pipeline flyloc::sim
              PRIVATE_DEPS flyloc::io flyloc::render flyloc::detection fmt::fmt nlohmann_json::nlohmann_json
              Boost::headers)
