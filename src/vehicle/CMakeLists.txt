# Vehicles the mission loop drives (include/flyloc/vehicle/vehicle.hpp, docs/simulator.md "The
# simulated vehicle"): the simulated quadrotor on the flight model's dynamics and wind, and the
# camera pose from a body pose and a mount.
flyloc_module(NAME vehicle PUBLIC_DEPS flyloc::core flyloc::sim)
