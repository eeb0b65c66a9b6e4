#include "convert.hpp"

#include <fmt/format.h>

#include <climits>
#include <cstdint>
#include <cmath>
#include <set>

#include "flyloc/core/error.hpp"
#include "flyloc/core/rotation.hpp"
#include "flyloc/geodesy/local_frame.hpp"
#include "flyloc/io/camera_file.hpp"
#include "flyloc/io/detections.hpp"
#include "flyloc/io/telemetry.hpp"

namespace flyloc::python {
namespace {

using Array = py::array_t<double, py::array::c_style | py::array::forcecast>;

// As io's telemetry readers: a quaternion's norm may be off 1 by this much (then normalized), the
// height above the ground is at most this.
constexpr double kMaxQuaternionNormError = 1e-3;
constexpr double kMaxAglM = 100000;
// How far R^T R may be from the identity for R_world_cam to count as a rotation.
constexpr double kMaxRotationError = 1e-6;

std::string shape_text(const Array& a) {
  std::string s = "(";
  for (py::ssize_t i = 0; i < a.ndim(); ++i) s += fmt::format("{}{}", i ? ", " : "", a.shape(i));
  return s + (a.ndim() == 1 ? ",)" : ")");
}

// `v` as a C-contiguous float64 array whose shape matches `shape` (-1: any length, which must be
// the same for every -1 of one array).
Array shaped(const py::object& v, const std::string& source, const std::string& field,
             std::initializer_list<py::ssize_t> shape, const char* shape_name) {
  Array a = Array::ensure(v);
  if (!a) {
    PyErr_Clear();
    throw InputError(source, 0, field, fmt::format("must be a numeric array of shape {}", shape_name));
  }
  bool ok = a.ndim() == static_cast<py::ssize_t>(shape.size());
  py::ssize_t i = 0;
  for (const py::ssize_t s : shape) {
    if (!ok) break;
    ok = s < 0 || a.shape(i) == s;
    ++i;
  }
  if (!ok) throw InputError(source, 0, field, fmt::format("must have shape {}, not {}", shape_name, shape_text(a)));
  return a;
}

double finite(double v, const std::string& source, int line, const std::string& field) {
  if (!std::isfinite(v)) throw InputError(source, line, field, fmt::format("must be finite, not {}", v));
  return v;
}

int integer(double v, const std::string& source, int line, const std::string& field) {
  if (!(std::isfinite(v) && v == std::floor(v) && v >= INT_MIN && v <= INT_MAX)) {
    throw InputError(source, line, field, fmt::format("{} is not an integer", v));
  }
  return static_cast<int>(v);
}

int row_line(py::ssize_t i) { return static_cast<int>(i + 1); }

// Frames and times must increase strictly, as in the files.
void check_order(const std::vector<CameraSample>& s, const std::string& source, int line) {
  if (s.size() < 2) return;
  const CameraSample& prev = s[s.size() - 2];
  const CameraSample& cur = s.back();
  if (cur.frame == prev.frame) throw InputError(source, line, "frame", fmt::format("duplicate frame {}", cur.frame));
  if (cur.frame < prev.frame) {
    throw InputError(source, line, "frame", fmt::format("frames must increase: {} after {}", cur.frame, prev.frame));
  }
  if (!(cur.time_s > prev.time_s)) {
    throw InputError(source, line, "time_s", fmt::format("time must increase: {} after {}", cur.time_s, prev.time_s));
  }
}

Quat unit_quaternion(double w, double x, double y, double z, const std::string& source, int line,
                     const std::string& field) {
  const Quat q(w, x, y, z);
  if (!(std::abs(q.norm() - 1) <= kMaxQuaternionNormError)) {
    throw InputError(source, line, field,
                     fmt::format("(qw, qx, qy, qz) has norm {}; must be a unit quaternion", q.norm()));
  }
  return q.normalized();
}

double agl(double h, const std::string& source, int line) {
  if (!(h >= 0 && h <= kMaxAglM)) {
    throw InputError(source, line, "agl_m", fmt::format("{} m is not a height above the ground (0 to {} m)", h, kMaxAglM));
  }
  return h;
}

void check_keys(const py::dict& d, const std::string& source, const std::set<std::string>& known) {
  for (const auto& [key, value] : d) {
    const auto k = py::str(key).cast<std::string>();
    if (!known.count(k)) {
      std::string list;
      for (const auto& n : known) list += (list.empty() ? "" : ", ") + n;
      throw InputError(source, 0, k, fmt::format("unknown key (the keys are {})", list));
    }
  }
}

Telemetry telemetry_from_dict(const py::dict& d, const std::string& src, const std::optional<Geodetic>& origin) {
  check_keys(d, src, {"frame", "time_s", "position", "R_world_cam", "quaternion", "ypr_deg", "agl_m", "origin"});
  const auto need = [&](const char* key) -> py::object {
    if (!d.contains(key) || d[key].is_none()) throw InputError(src, 0, key, "missing");
    return d[key];
  };
  const Array frame = shaped(need("frame"), src, "frame", {-1}, "(N,)");
  const py::ssize_t n = frame.shape(0);
  if (n == 0) throw InputError(src, 0, "frame", "has no rows");
  const Array time = shaped(need("time_s"), src, "time_s", {n}, "(N,)");
  const Array position = shaped(need("position"), src, "position", {n, 3}, "(N, 3)");
  // Which orientation wins when several are given: the exact one first (read_telemetry's dict has
  // R_world_cam and ypr_deg), as the reader prefers the quaternion to the angles.
  const bool has_R = d.contains("R_world_cam") && !d["R_world_cam"].is_none();
  const bool has_q = d.contains("quaternion") && !d["quaternion"].is_none();
  const bool has_ypr = d.contains("ypr_deg") && !d["ypr_deg"].is_none();
  if (!has_R && !has_q && !has_ypr) {
    throw InputError(src, 0, "R_world_cam", "missing: give R_world_cam (N, 3, 3), quaternion (N, 4) or ypr_deg (N, 3)");
  }
  const Array R = has_R ? shaped(d["R_world_cam"], src, "R_world_cam", {n, 3, 3}, "(N, 3, 3)") : Array();
  const Array q = !has_R && has_q ? shaped(d["quaternion"], src, "quaternion", {n, 4}, "(N, 4)") : Array();
  const Array ypr = !has_R && !has_q ? shaped(d["ypr_deg"], src, "ypr_deg", {n, 3}, "(N, 3)") : Array();
  const bool has_agl = d.contains("agl_m") && !d["agl_m"].is_none();
  const Array agl_m = has_agl ? shaped(d["agl_m"], src, "agl_m", {n}, "(N,)") : Array();

  Telemetry t;
  t.origin = origin ? origin : geodetic_arg(d.contains("origin") ? py::object(d["origin"]) : py::object(py::none()), src, "origin");
  const auto f = frame.unchecked<1>();
  const auto ts = time.unchecked<1>();
  const auto p = position.unchecked<2>();
  for (py::ssize_t i = 0; i < n; ++i) {
    const int line = row_line(i);
    CameraSample s;
    s.frame = integer(f(i), src, line, "frame");
    s.time_s = finite(ts(i), src, line, "time_s");
    for (int k = 0; k < 3; ++k) s.T_world_cam.t[k] = finite(p(i, k), src, line, "position");
    if (has_R) {
      const auto r = R.unchecked<3>();
      for (int a = 0; a < 3; ++a) {
        for (int b = 0; b < 3; ++b) s.T_world_cam.R(a, b) = finite(r(i, a, b), src, line, "R_world_cam");
      }
      const Mat3& M = s.T_world_cam.R;
      if (!((M.transpose() * M - Mat3::Identity()).norm() <= kMaxRotationError && M.determinant() > 0)) {
        throw InputError(src, line, "R_world_cam", "is not a rotation matrix");
      }
    } else if (has_q) {
      const auto u = q.unchecked<2>();
      for (int k = 0; k < 4; ++k) (void)finite(u(i, k), src, line, "quaternion");
      s.T_world_cam.R = unit_quaternion(u(i, 0), u(i, 1), u(i, 2), u(i, 3), src, line, "quaternion").toRotationMatrix();
    } else {
      const auto a = ypr.unchecked<2>();
      for (int k = 0; k < 3; ++k) (void)finite(a(i, k), src, line, "ypr_deg");
      s.T_world_cam.R = R_world_cam_from_ypr(deg2rad(a(i, 0)), deg2rad(a(i, 1)), deg2rad(a(i, 2)));
    }
    if (has_agl) s.agl_m = agl(agl_m.at(i), src, line);
    t.samples.push_back(s);
    check_order(t.samples, src, line);
  }
  return t;
}

}  // namespace

bool is_path(const py::object& arg) { return py::isinstance<py::str>(arg); }

std::string source_name(const py::object& arg, const std::string& keyword) {
  return is_path(arg) ? arg.cast<std::string>() : "<" + keyword + ">";
}

std::optional<Geodetic> geodetic_arg(const py::object& arg, const std::string& source, const std::string& keyword) {
  if (arg.is_none()) return std::nullopt;
  const Array a = shaped(arg, source, keyword, {3}, "(3,): lat_deg, lon_deg, alt_m");
  const Geodetic g{a.at(0), a.at(1), a.at(2)};
  if (const auto bad = geodetic_problem(g); !bad.field.empty()) {
    throw InputError(source, 0, keyword, fmt::format("{}: {}", bad.field, bad.message));
  }
  return g;
}

CameraModel camera_arg(const py::object& arg, const std::string& keyword) {
  if (is_path(arg)) return io::read_camera_file(arg.cast<std::string>());
  const std::string src = source_name(arg, keyword);
  if (!py::isinstance<py::dict>(arg)) {
    throw InputError(src, 0, "", "must be a camera file's path or a dict {width, height, fx, fy, cx, cy, distortion}");
  }
  const auto d = arg.cast<py::dict>();
  check_keys(d, src, {"width", "height", "fx", "fy", "cx", "cy", "distortion"});
  const auto number = [&](const char* key) {
    if (!d.contains(key)) throw InputError(src, 0, key, "missing");
    return shaped(d[key], src, key, {}, "()").at();
  };
  const double w = number("width"), h = number("height");
  std::vector<double> distortion;
  if (d.contains("distortion") && !d["distortion"].is_none()) {
    const Array k = shaped(d["distortion"], src, "distortion", {-1}, "(K,)");
    distortion.assign(k.data(), k.data() + k.size());
  }
  CameraModel c(integer(w, src, 0, "width"), integer(h, src, 0, "height"), number("fx"), number("fy"), number("cx"),
                number("cy"), distortion);
  // The camera's own sentence names the file format's keys; here they are the dict's.
  const std::string bad = c.validate();
  if (!bad.empty()) {
    const std::string key = bad.rfind("image_width", 0) == 0    ? "width"
                            : bad.rfind("image_height", 0) == 0 ? "height"
                            : bad.rfind("distortion", 0) == 0   ? "distortion"
                                                                : "fx";
    throw InputError(src, 0, key, bad);
  }
  return c;
}

Telemetry telemetry_arg(const py::object& arg, const std::string& keyword, const std::optional<Geodetic>& origin) {
  if (is_path(arg)) return io::read_telemetry(arg.cast<std::string>(), {.origin = origin});
  const std::string src = source_name(arg, keyword);
  if (!py::isinstance<py::dict>(arg)) {
    throw InputError(src, 0, "", "must be a telemetry file's path, a dict of arrays or an (N, 8) array");
  }
  return telemetry_from_dict(arg.cast<py::dict>(), src, origin);
}

std::vector<Detection> detections_arg(const py::object& arg, const std::string& keyword) {
  if (is_path(arg)) return io::read_detections(arg.cast<std::string>());
  const std::string src = source_name(arg, keyword);
  Array a = Array::ensure(arg);
  if (!a) {
    PyErr_Clear();
    throw InputError(src, 0, "", "must be a detections file's path or a numeric (N, 7) array");
  }
  if (a.ndim() != 2 || (a.shape(1) != 6 && a.shape(1) != 7 && a.shape(1) != 10)) {
    throw InputError(src, 0, "", fmt::format("must have shape (N, 7): frame, id, left, top, width, height, conf "
                                             "(or N, 6 without conf, or N, 10 as MOT rows), not {}",
                                             shape_text(a)));
  }
  if (a.shape(0) == 0) throw InputError(src, 0, "", "has no rows");
  const auto r = a.unchecked<2>();
  std::vector<Detection> out;
  for (py::ssize_t i = 0; i < a.shape(0); ++i) {
    const int line = row_line(i);
    Detection d;
    d.frame = integer(r(i, 0), src, line, "frame");
    d.id = integer(r(i, 1), src, line, "id");
    if (d.id == 0 || d.id < -1) {
      throw InputError(src, line, "id", fmt::format("must be >= 1, or -1 for unassociated, not {}", d.id));
    }
    d.box = {finite(r(i, 2), src, line, "bb_left"), finite(r(i, 3), src, line, "bb_top"),
             finite(r(i, 4), src, line, "bb_width"), finite(r(i, 5), src, line, "bb_height")};
    if (!(d.box.width > 0)) throw InputError(src, line, "bb_width", "must be positive");
    if (!(d.box.height > 0)) throw InputError(src, line, "bb_height", "must be positive");
    d.confidence = a.shape(1) > 6 ? finite(r(i, 6), src, line, "conf") : 1.0;
    d.source_line = line;
    out.push_back(d);
  }
  return out;
}

std::vector<FrameTime> frame_times_arg(const py::object& arg, const std::string& keyword) {
  if (is_path(arg)) return io::read_frame_times(arg.cast<std::string>());
  const std::string src = source_name(arg, keyword);
  const Array a = shaped(arg, src, "", {-1, 2}, "(N, 2): frame, time_s");
  const auto r = a.unchecked<2>();
  std::vector<FrameTime> out;
  for (py::ssize_t i = 0; i < a.shape(0); ++i) {
    const int line = row_line(i);
    const FrameTime f{integer(r(i, 0), src, line, "frame"), finite(r(i, 1), src, line, "time_s"), line};
    if (!out.empty() && !(f.frame > out.back().frame)) {
      throw InputError(src, line, "frame", fmt::format("frames must increase: {} after {}", f.frame, out.back().frame));
    }
    if (!out.empty() && !(f.time_s > out.back().time_s)) {
      throw InputError(src, line, "time_s", fmt::format("time must increase: {} after {}", f.time_s, out.back().time_s));
    }
    out.push_back(f);
  }
  return out;
}

namespace {

template <typename Sample>
void check_stream(const std::vector<Sample>& s, const std::string& src, const char* what) {
  for (std::size_t i = 1; i < s.size(); ++i) {
    if (!(s[i].time_s > s[i - 1].time_s)) {
      throw InputError(src, s[i].source_line, "time_s",
                       fmt::format("time must increase within the {} stream: {} after {}", what, s[i].time_s,
                                   s[i - 1].time_s));
    }
  }
  if (s.size() < 2) {
    throw InputError(src, 0, "time_s",
                     fmt::format("the {} stream has {} samples; interpolation needs at least 2", what, s.size()));
  }
}

}  // namespace

TelemetryStreams streams_arg(const py::object& gps, const py::object& attitude, const std::optional<Geodetic>& origin) {
  TelemetryStreams s;
  if (is_path(gps)) {
    s = io::read_telemetry_streams(gps.cast<std::string>(), io::StreamContent::kPosition, {.origin = origin});
  } else {
    const std::string src = source_name(gps, "gps");
    const Array a = Array::ensure(gps);
    if (!a || a.ndim() != 2 || (a.shape(1) != 4 && a.shape(1) != 5)) {
      PyErr_Clear();
      throw InputError(src, 0, "", "must be a position stream file's path or an (N, 4) array: time_s, x_m, y_m, z_m "
                                   "(N, 5 with agl_m)");
    }
    const auto r = a.unchecked<2>();
    for (py::ssize_t i = 0; i < a.shape(0); ++i) {
      const int line = row_line(i);
      PositionSample p;
      p.time_s = finite(r(i, 0), src, line, "time_s");
      for (int k = 0; k < 3; ++k) p.p_world[k] = finite(r(i, k + 1), src, line, "position");
      p.source_line = line;
      if (a.shape(1) == 5) p.agl_m = agl(r(i, 4), src, line);
      s.positions.push_back(p);
    }
    check_stream(s.positions, src, "position");
    s.origin = origin;
    s.position_source = src;
  }
  if (is_path(attitude)) {
    const std::string path = attitude.cast<std::string>();
    s.attitudes = io::read_telemetry_streams(path, io::StreamContent::kAttitude, {.origin = origin}).attitudes;
    s.attitude_source = path;
  } else {
    const std::string src = source_name(attitude, "attitude");
    const Array a = Array::ensure(attitude);
    if (!a || a.ndim() != 2 || (a.shape(1) != 4 && a.shape(1) != 5)) {
      PyErr_Clear();
      throw InputError(src, 0, "", "must be an attitude stream file's path, an (N, 5) array time_s, qw, qx, qy, qz "
                                   "or an (N, 4) array time_s, yaw_deg, pitch_deg, roll_deg");
    }
    const auto r = a.unchecked<2>();
    const bool quaternion = a.shape(1) == 5;
    for (py::ssize_t i = 0; i < a.shape(0); ++i) {
      const int line = row_line(i);
      AttitudeSample q;
      q.time_s = finite(r(i, 0), src, line, "time_s");
      const char* field = quaternion ? "quaternion" : "ypr_deg";
      for (py::ssize_t k = 1; k < a.shape(1); ++k) (void)finite(r(i, k), src, line, field);
      q.q_world_cam = quaternion ? unit_quaternion(r(i, 1), r(i, 2), r(i, 3), r(i, 4), src, line, field)
                                 : Quat(R_world_cam_from_ypr(deg2rad(r(i, 1)), deg2rad(r(i, 2)), deg2rad(r(i, 3))));
      q.source_line = line;
      s.attitudes.push_back(q);
    }
    check_stream(s.attitudes, src, "attitude");
    s.attitude_source = src;
  }
  return s;
}

py::array_t<double> matrix_array(const Eigen::MatrixXd& m) {
  py::array_t<double> a({m.rows(), m.cols()});
  auto w = a.mutable_unchecked<2>();
  for (Eigen::Index r = 0; r < m.rows(); ++r) {
    for (Eigen::Index c = 0; c < m.cols(); ++c) w(r, c) = m(r, c);
  }
  return a;
}

py::dict camera_dict(const CameraModel& c) {
  py::dict d;
  d["width"] = c.width();
  d["height"] = c.height();
  d["fx"] = c.fx();
  d["fy"] = c.fy();
  d["cx"] = c.cx();
  d["cy"] = c.cy();
  d["distortion"] = py::array_t<double>(static_cast<py::ssize_t>(c.distortion().size()), c.distortion().data());
  return d;
}

py::dict telemetry_dict(const Telemetry& t) {
  const auto n = static_cast<py::ssize_t>(t.samples.size());
  py::array_t<std::int64_t> frame(n);
  py::array_t<double> time(n), position({n, py::ssize_t{3}}), R({n, py::ssize_t{3}, py::ssize_t{3}}),
      ypr({n, py::ssize_t{3}}), agl_m(n);
  auto f = frame.mutable_unchecked<1>();
  auto ts = time.mutable_unchecked<1>();
  auto p = position.mutable_unchecked<2>();
  auto r = R.mutable_unchecked<3>();
  auto a = ypr.mutable_unchecked<2>();
  auto h = agl_m.mutable_unchecked<1>();
  bool all_agl = n > 0;
  for (py::ssize_t i = 0; i < n; ++i) {
    const CameraSample& s = t.samples[static_cast<std::size_t>(i)];
    f(i) = s.frame;
    ts(i) = s.time_s;
    for (int k = 0; k < 3; ++k) p(i, k) = s.T_world_cam.t[k];
    for (int j = 0; j < 3; ++j) {
      for (int k = 0; k < 3; ++k) r(i, j, k) = s.T_world_cam.R(j, k);
    }
    const YawPitchRoll e = ypr_from_R_world_cam(s.T_world_cam.R);
    a(i, 0) = rad2deg(e.yaw_rad);
    a(i, 1) = rad2deg(e.pitch_rad);
    a(i, 2) = rad2deg(e.roll_rad);
    all_agl = all_agl && s.agl_m.has_value();
    h(i) = s.agl_m.value_or(NAN);
  }
  py::dict d;
  d["frame"] = frame;
  d["time_s"] = time;
  d["position"] = position;
  d["R_world_cam"] = R;
  d["ypr_deg"] = ypr;
  if (all_agl) d["agl_m"] = agl_m;
  d["origin"] = t.origin ? py::object(py::make_tuple(t.origin->lat_deg, t.origin->lon_deg, t.origin->alt_m))
                         : py::object(py::none());
  return d;
}

py::array_t<double> detections_array(std::span<const Detection> detections) {
  py::array_t<double> a({static_cast<py::ssize_t>(detections.size()), py::ssize_t{7}});
  auto w = a.mutable_unchecked<2>();
  for (std::size_t i = 0; i < detections.size(); ++i) {
    const Detection& d = detections[i];
    const auto r = static_cast<py::ssize_t>(i);
    w(r, 0) = d.frame;
    w(r, 1) = d.id;
    w(r, 2) = d.box.left;
    w(r, 3) = d.box.top;
    w(r, 4) = d.box.width;
    w(r, 5) = d.box.height;
    w(r, 6) = d.confidence;
  }
  return a;
}

py::array_t<double> truth_array(std::span<const TruthRow> truth) {
  py::array_t<double> a({static_cast<py::ssize_t>(truth.size()), py::ssize_t{9}});
  auto w = a.mutable_unchecked<2>();
  for (std::size_t i = 0; i < truth.size(); ++i) {
    const TruthRow& t = truth[i];
    const auto r = static_cast<py::ssize_t>(i);
    w(r, 0) = t.frame;
    w(r, 1) = t.id;
    w(r, 2) = t.time_s;
    for (int k = 0; k < 3; ++k) {
      w(r, 3 + k) = t.p_world[k];
      w(r, 6 + k) = t.v_world[k];
    }
  }
  return a;
}

py::array_t<double> frame_times_array(std::span<const FrameTime> frames) {
  py::array_t<double> a({static_cast<py::ssize_t>(frames.size()), py::ssize_t{2}});
  auto w = a.mutable_unchecked<2>();
  for (std::size_t i = 0; i < frames.size(); ++i) {
    w(static_cast<py::ssize_t>(i), 0) = frames[i].frame;
    w(static_cast<py::ssize_t>(i), 1) = frames[i].time_s;
  }
  return a;
}

}  // namespace flyloc::python
