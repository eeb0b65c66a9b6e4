flyloc_module(NAME eval PUBLIC_DEPS flyloc::pipeline flyloc::sim
              PRIVATE_DEPS flyloc::io fmt::fmt nlohmann_json::nlohmann_json Boost::headers)
