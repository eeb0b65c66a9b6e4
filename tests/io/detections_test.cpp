#include "flyloc/io/detections.hpp"

#include <gtest/gtest.h>

#include "io_test_util.hpp"

namespace flyloc::io {
namespace {

using flyloc::testing::expect_input_error;
using flyloc::testing::TempDir;

TEST(Detections, ReadsMotChallengeRows) {
  const TempDir dir;
  // 10 fields (MOT16 det.txt), 7 fields, and 9; -1 = unassociated; integral decimals accepted.
  const auto path = dir.write("det.txt",
                              "1,1,100.5,200,40,80,0.9,-1,-1,-1\n"
                              "1,-1, 10, 20, 4, 8, 0.25\r\n"
                              "2.0,7,0,0,1,1,1,5,6\n\n");
  const auto dets = read_detections(path);
  ASSERT_EQ(dets.size(), 3U);
  EXPECT_EQ(dets[0].frame, 1);
  EXPECT_EQ(dets[0].id, 1);
  EXPECT_EQ(dets[0].box.left, 100.5);
  EXPECT_EQ(dets[0].box.height, 80.0);
  EXPECT_EQ(dets[0].box.center(), Vec2(120.5, 240.0));  // the object's image point
  EXPECT_EQ(dets[0].confidence, 0.9);
  EXPECT_EQ(dets[0].source_line, 1);
  EXPECT_EQ(dets[1].id, -1);
  EXPECT_EQ(dets[1].confidence, 0.25);
  EXPECT_EQ(dets[1].source_line, 2);
  EXPECT_EQ(dets[2].frame, 2);
  EXPECT_EQ(dets[2].source_line, 3);
}

TEST(Detections, RoundTrip) {
  const TempDir dir;
  std::vector<Detection> dets(2);
  dets[0] = {3, 2, {1.0 / 3, 2.0 / 3, 40.125, 1e-3}, 0.1, 0};
  dets[1] = {4, -1, {-5.5, 700.25, 12, 24}, 1.0, 0};
  write_detections(dir.path("det.txt"), dets);
  EXPECT_EQ(dir.read("det.txt"), detections_to_csv(dets));
  EXPECT_EQ(dir.read("det.txt").substr(dir.read("det.txt").find('\n') + 1),
            "4,-1,-5.5,700.25,12,24,1,-1,-1,-1\n");
  const auto back = read_detections(dir.path("det.txt"));
  ASSERT_EQ(back.size(), 2U);
  for (std::size_t i = 0; i < 2; ++i) {
    EXPECT_EQ(back[i].frame, dets[i].frame);
    EXPECT_EQ(back[i].id, dets[i].id);
    EXPECT_EQ(back[i].box.left, dets[i].box.left);  // exact: shortest round-trip digits
    EXPECT_EQ(back[i].box.top, dets[i].box.top);
    EXPECT_EQ(back[i].box.width, dets[i].box.width);
    EXPECT_EQ(back[i].box.height, dets[i].box.height);
    EXPECT_EQ(back[i].confidence, dets[i].confidence);
    EXPECT_EQ(back[i].source_line, static_cast<int>(i) + 1);
  }
}

TEST(Detections, Errors) {
  const TempDir dir;
  const auto fails = [&](const std::string& name, const std::string& content, int line,
                         const std::string& field) {
    const auto path = dir.write(name, content);
    return expect_input_error([&] { (void)read_detections(path); }, path, line, field);
  };
  const std::string ok = "1,1,10,10,5,5,1\n";
  expect_input_error([&] { (void)read_detections(dir.path("none.txt")); }, dir.path("none.txt"), 0,
                     "");
  fails("empty.txt", "\n", 0, "");
  EXPECT_NE(fails("few.txt", ok + "1,1,10,10,5,5\n", 2, "").find("expected 7 to 10 fields"),
            std::string::npos);
  fails("many.txt", ok + "1,1,10,10,5,5,1,-1,-1,-1,9\n", 2, "");
  fails("frame.txt", ok + "x,1,10,10,5,5,1\n", 2, "frame");
  fails("frame_float.txt", ok + "1.5,1,10,10,5,5,1\n", 2, "frame");
  fails("id_float.txt", ok + "1,2.5,10,10,5,5,1\n", 2, "id");
  fails("id_zero.txt", ok + "1,0,10,10,5,5,1\n", 2, "id");
  fails("id_neg.txt", ok + "1,-2,10,10,5,5,1\n", 2, "id");
  fails("left.txt", ok + "1,1,nan,10,5,5,1\n", 2, "bb_left");
  fails("top.txt", ok + "1,1,10,abc,5,5,1\n", 2, "bb_top");
  fails("width.txt", ok + "1,1,10,10,0,5,1\n", 2, "bb_width");
  fails("height.txt", ok + "1,1,10,10,5,-1,1\n", 2, "bb_height");
  fails("conf.txt", ok + "1,1,10,10,5,5,inf\n", 2, "conf");
}

}  // namespace
}  // namespace flyloc::io
