// flight_log.csv's text (docs/formats.md, "Flight log (flight_log.csv)").
#include <fmt/format.h>

#include "flyloc/mission/mission.hpp"

namespace flyloc::mission {

std::string flight_log_csv(const std::vector<FlightLogRow>& log) {
  std::string s = "time_s,phase,cycle,frame,x_m,y_m,z_m,vx_mps,vy_mps,vz_mps,yaw_deg,sp_vx_mps,sp_vy_mps,sp_vz_mps,"
                  "armed,in_air,limited\n";
  for (const auto& r : log) {
    s += fmt::format("{:.3f},{},{},{},{:.4f},{:.4f},{:.4f},{:.4f},{:.4f},{:.4f},{:.3f},{:.4f},{:.4f},{:.4f},{:d},{:d},{:d}\n",
                     r.time_s, to_string(r.phase), r.cycle, r.frame, r.p_world.x(), r.p_world.y(), r.p_world.z(),
                     r.v_world.x(), r.v_world.y(), r.v_world.z(), r.yaw_rad * 180.0 / 3.14159265358979323846,
                     r.v_setpoint.x(), r.v_setpoint.y(), r.v_setpoint.z(), r.armed ? 1 : 0, r.in_air ? 1 : 0,
                     r.limited ? 1 : 0);
  }
  return s;
}

}  // namespace flyloc::mission
