#include "flyloc/io/estimate_lines.hpp"

#include <algorithm>
#include <array>

#include "json_fields.hpp"
#include "text_file.hpp"

namespace flyloc::io {
namespace {

constexpr std::array kStatuses{Status::kOk, Status::kUnobservable, Status::kInsufficient, Status::kFailed};

Json vector_json(const Vec3& v) { return Json::array({v.x(), v.y(), v.z()}); }

// Keys that carry a number only for an ok status.
constexpr std::array kOkOnly{"position", "velocity", "covariance", "model", "range_m"};

}  // namespace

std::string estimate_line_json(const StreamEstimate& se) {
  const Estimate& e = se.estimate;
  Json j;
  j["schema"] = kEstimateSchema;
  j["frame"] = se.frame;
  j["time_s"] = se.time_s;
  j["id"] = se.id;
  j["status"] = std::string(to_string(e.status));
  // A state that is not ok is not a number anyone should use: no position, velocity or covariance.
  if (e.ok()) {
    j["position"] = vector_json(e.state.position);
    j["velocity"] = vector_json(e.state.velocity);
    Json rows = Json::array();
    for (int r = 0; r < 6; ++r) {
      Json row = Json::array();
      for (int c = 0; c < 6; ++c) row.push_back(e.state.covariance(r, c));
      rows.push_back(std::move(row));
    }
    j["covariance"] = std::move(rows);
  }
  j["message"] = e.message;
  j["method"] = e.method;
  if (e.ok()) {
    j["model"] = e.model;  // without an answer, no model was chosen
    j["range_m"] = e.range_m;
  }
  j["observations"] = se.observations;
  // dump() escapes control characters, so a message's newline cannot break the line.
  return j.dump() + "\n";
}

StreamEstimate parse_estimate_line(std::string_view line, const std::string& source, int line_number) {
  if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
  const JsonFields in(source, line_number);
  Json j;
  try {
    j = Json::parse(line);
  } catch (const Json::exception& e) {
    throw in.error("", "not valid JSON: " + json_error_text(e));
  }
  if (!j.is_object()) throw in.error("", "must be a JSON object");
  const std::string schema = in.string(in.at(j, "schema", ""), "schema");
  if (schema != kEstimateSchema) {
    throw in.error("schema", "expected \"" + std::string(kEstimateSchema) + "\", found \"" + schema + "\"");
  }
  StreamEstimate se;
  Estimate& e = se.estimate;
  se.frame = in.integer(in.at(j, "frame", ""), "frame");
  se.time_s = in.number(in.at(j, "time_s", ""), "time_s");
  se.id = in.integer(in.at(j, "id", ""), "id");
  const std::string status = in.string(in.at(j, "status", ""), "status");
  const auto it = std::find_if(kStatuses.begin(), kStatuses.end(), [&](Status s) { return to_string(s) == status; });
  if (it == kStatuses.end()) {
    throw in.error("status", "unknown status '" + status + "' (ok, unobservable, insufficient, failed)");
  }
  e.status = *it;
  e.state.frame = se.frame;
  e.state.time_s = se.time_s;
  if (e.ok()) {
    e.state.position = in.vec3(in.at(j, "position", ""), "position");
    e.state.velocity = in.vec3(in.at(j, "velocity", ""), "velocity");
    e.state.covariance = in.matrix<6, 6>(in.at(j, "covariance", ""), "covariance");
    if (in.present(j, "range_m")) e.range_m = in.number(j["range_m"], "range_m");
  } else {
    for (const char* key : kOkOnly) {
      if (in.present(j, key)) throw in.error(key, "must be absent when the status is not ok (it is " + status + ")");
    }
  }
  if (in.present(j, "message")) e.message = in.string(j["message"], "message");
  if (in.present(j, "method")) e.method = in.string(j["method"], "method");
  if (in.present(j, "model")) e.model = in.string(j["model"], "model");
  if (in.present(j, "observations")) {
    se.observations = in.integer(j["observations"], "observations");
    if (se.observations < 0) throw in.error("observations", "must not be negative");
  }
  return se;
}

std::vector<StreamEstimate> read_estimate_lines(const std::string& path) {
  const std::string text = read_text_file(path);
  std::vector<std::string_view> lines;
  for (std::size_t start = 0; start < text.size();) {
    const std::size_t end = std::min(text.find('\n', start), text.size());
    lines.push_back(std::string_view(text).substr(start, end - start));
    start = end + 1;
  }
  const auto blank = [](std::string_view l) { return l.empty() || l == "\r"; };
  while (!lines.empty() && blank(lines.back())) lines.pop_back();
  std::vector<StreamEstimate> out;
  for (std::size_t i = 0; i < lines.size(); ++i) {
    const int number = static_cast<int>(i) + 1;
    if (blank(lines[i])) throw InputError(path, number, "", "blank line (allowed only at the end of the file)");
    out.push_back(parse_estimate_line(lines[i], path, number));
  }
  return out;
}

}  // namespace flyloc::io
