# Flight logs as pose sources (docs/formats.md, "Flight logs"): readers for PX4 ULog, MAVLink tlog
# (on the mavlink module's parser), ArduPilot DataFlash and DJI SRT into core's FlightLog, and the
# camera poses of a log (the vehicle's mount and the frames conventions from vehicle/).
flyloc_module(NAME flightlog PUBLIC_DEPS flyloc::core flyloc::geodesy flyloc::mavlink flyloc::vehicle
              PRIVATE_DEPS fmt::fmt)
