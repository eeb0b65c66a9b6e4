# The vehicles the mission loop flies (include/flyloc/vehicle/vehicle.hpp): a MAVLink autopilot in
# offboard velocity control over UDP (docs/mavlink.md, "The offboard vehicle").
flyloc_module(NAME vehicle PUBLIC_DEPS flyloc::core flyloc::mavlink)
