flyloc_module(NAME geodesy PUBLIC_DEPS flyloc::core PRIVATE_DEPS ${GeographicLib_LIBRARIES})
target_include_directories(flyloc_geodesy PRIVATE ${GeographicLib_INCLUDE_DIRS})
