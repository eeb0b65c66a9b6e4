# Vehicles the mission loop drives (include/flyloc/vehicle/vehicle.hpp): the simulated quadrotor on
# the flight model's dynamics and wind (docs/simulator.md "The simulated vehicle"), the camera pose
# from a body pose and a mount, and a MAVLink autopilot in offboard velocity control over UDP
# (docs/mavlink.md, "The offboard vehicle").
flyloc_module(NAME vehicle PUBLIC_DEPS flyloc::core flyloc::sim flyloc::mavlink)
