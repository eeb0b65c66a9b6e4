flyloc_module(NAME geodesy PUBLIC_DEPS flyloc::core PRIVATE_DEPS GeographicLib::GeographicLib)
