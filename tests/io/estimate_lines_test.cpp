#include "flyloc/io/estimate_lines.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <limits>

#include "io_test_util.hpp"

namespace flyloc::io {
namespace {

using flyloc::testing::expect_input_error;
using flyloc::testing::TempDir;

StreamEstimate ok_estimate() {
  StreamEstimate s;
  s.frame = 17;
  s.time_s = 3.2;
  s.id = 2;
  s.observations = 17;
  Estimate& e = s.estimate;
  e.status = Status::kOk;
  e.message = "static model kept (likelihood ratio 1.3 on 2 dof, p = 0.52)\nsecond \"line\"";
  e.method = "auto";
  e.model = "ground_constant_velocity";
  e.state.frame = 17;
  e.state.time_s = 3.2;
  e.state.position = Vec3(-12.5, 10.0 / 3, 1e-300);
  e.state.velocity = Vec3(-0.99, 0.1 + 0.2, -0.0);
  for (int r = 0; r < 6; ++r) {
    for (int c = 0; c < 6; ++c) e.state.covariance(r, c) = 0.01 * (r + 1) * (c + 1) + (r == c) / 7.0;
  }
  e.range_m = 10.123456789;
  return s;
}

StreamEstimate insufficient_estimate() {
  StreamEstimate s;
  s.frame = 2;
  s.time_s = 0.2;
  s.id = 1;
  s.observations = 2;
  Estimate& e = s.estimate;
  e.status = Status::kInsufficient;
  e.message = "auto needs at least 3 frames; the target was seen in 2";
  e.method = "auto";
  e.state.position = Vec3(1, 2, 3);  // garbage the estimator left behind: never written
  e.range_m = 99;
  return s;
}

TEST(EstimateLines, OneLineWithTheDocumentedFieldsFirst) {
  const std::string line = estimate_line_json(ok_estimate());
  ASSERT_FALSE(line.empty());
  EXPECT_EQ(line.back(), '\n');
  EXPECT_EQ(std::count(line.begin(), line.end(), '\n'), 1) << line;
  EXPECT_EQ(line.rfind(R"({"schema":"flyloc.estimate/1","frame":17,"time_s":3.2,"id":2,"status":"ok",)"
                       R"("position":[-12.5,3.3333333333333335,1e-300],)",
                       0),
            0u)
      << line;
  EXPECT_NE(line.find(R"("model":"ground_constant_velocity","range_m":10.123456789,"observations":17})"),
            std::string::npos)
      << line;
}

TEST(EstimateLines, RoundTripIsExact) {
  const StreamEstimate a = ok_estimate();
  const std::string line = estimate_line_json(a);
  const StreamEstimate b = parse_estimate_line(std::string_view(line).substr(0, line.size() - 1));
  EXPECT_EQ(b.frame, a.frame);
  EXPECT_EQ(b.time_s, a.time_s);
  EXPECT_EQ(b.id, a.id);
  EXPECT_EQ(b.observations, a.observations);
  EXPECT_EQ(b.estimate.status, Status::kOk);
  EXPECT_EQ(b.estimate.message, a.estimate.message);
  EXPECT_EQ(b.estimate.method, a.estimate.method);
  EXPECT_EQ(b.estimate.model, a.estimate.model);
  EXPECT_EQ(b.estimate.state.frame, a.frame);
  EXPECT_EQ(b.estimate.state.time_s, a.time_s);
  EXPECT_TRUE(b.estimate.state.position == a.estimate.state.position) << b.estimate.state.position.transpose();
  EXPECT_TRUE(b.estimate.state.velocity == a.estimate.state.velocity);
  EXPECT_TRUE(b.estimate.state.covariance == a.estimate.state.covariance);
  EXPECT_EQ(b.estimate.range_m, a.estimate.range_m);
  // Written again, the same bytes.
  EXPECT_EQ(estimate_line_json(b), line);
}

TEST(EstimateLines, NoNumberWithoutAnAnswer) {
  for (const Status status : {Status::kInsufficient, Status::kUnobservable, Status::kFailed}) {
    StreamEstimate s = insufficient_estimate();
    s.estimate.status = status;
    const std::string line = estimate_line_json(s);
    for (const char* key : {"\"position\"", "\"velocity\"", "\"covariance\"", "\"model\"", "\"range_m\""}) {
      EXPECT_EQ(line.find(key), std::string::npos) << key << " in " << line;
    }
    EXPECT_NE(line.find("\"status\":\"" + std::string(to_string(status)) + "\""), std::string::npos) << line;
    const StreamEstimate b = parse_estimate_line(line);
    EXPECT_EQ(b.estimate.status, status);
    EXPECT_EQ(b.estimate.message, s.estimate.message);
    EXPECT_EQ(b.observations, 2);
    EXPECT_TRUE(b.estimate.state.position.isZero());
  }
}

TEST(EstimateLines, ReadsAFileAndNamesTheLineAndKeyOfAnError) {
  TempDir dir;
  const std::string good = estimate_line_json(insufficient_estimate()) + estimate_line_json(ok_estimate());
  const auto read = read_estimate_lines(dir.write("e.jsonl", good + "\n\n"));
  ASSERT_EQ(read.size(), 2u);
  EXPECT_EQ(read[0].estimate.status, Status::kInsufficient);
  EXPECT_EQ(read[1].id, 2);
  std::string crlf;
  for (char c : good) crlf += c == '\n' ? std::string("\r\n") : std::string(1, c);
  EXPECT_EQ(read_estimate_lines(dir.write("crlf.jsonl", crlf)).size(), 2u);
}

TEST(EstimateLines, RejectsWhatCannotBeRight) {
  TempDir dir;
  const std::string first = estimate_line_json(insufficient_estimate());
  const auto fails = [&](const std::string& second, const std::string& field) {
    const std::string path = dir.write("bad.jsonl", first + second + "\n");
    return expect_input_error([&] { (void)read_estimate_lines(path); }, path, 2, field);
  };
  fails("{\"schema\":\"flyloc.estimate/1\",", "");  // not valid JSON
  fails("[1,2]", "");
  fails(R"({"schema":"flyloc.estimate/2","frame":1,"time_s":0,"id":1,"status":"ok"})", "schema");
  fails(R"({"schema":"flyloc.estimate/1","time_s":0,"id":1,"status":"failed"})", "frame");
  fails(R"({"schema":"flyloc.estimate/1","frame":1.5,"time_s":0,"id":1,"status":"failed"})", "frame");
  fails(R"({"schema":"flyloc.estimate/1","frame":1,"time_s":0,"id":1,"status":"great"})", "status");
  fails(R"({"schema":"flyloc.estimate/1","frame":1,"time_s":0,"id":1,"status":"ok"})", "position");
  fails(R"({"schema":"flyloc.estimate/1","frame":1,"time_s":0,"id":1,"status":"ok","position":[1,2,3],)"
        R"("velocity":[0,0,0],"covariance":[[1,0],[0,1]]})",
        "covariance");
  fails(R"({"schema":"flyloc.estimate/1","frame":1,"time_s":0,"id":1,"status":"unobservable","position":[1,2,3]})",
        "position");
  fails(R"({"schema":"flyloc.estimate/1","frame":1,"time_s":0,"id":1,"status":"failed","observations":-1})",
        "observations");
  // A blank line between lines.
  const std::string path = dir.write("blank.jsonl", first + "\n" + first);
  expect_input_error([&] { (void)read_estimate_lines(path); }, path, 2, "");
  expect_input_error([&] { (void)read_estimate_lines(dir.path("missing.jsonl")); }, dir.path("missing.jsonl"), 0, "");
}

}  // namespace
}  // namespace flyloc::io
