flyloc_module(NAME eval PUBLIC_DEPS flyloc::pipeline flyloc::sim PRIVATE_DEPS fmt::fmt nlohmann_json::nlohmann_json)
