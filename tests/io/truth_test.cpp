#include "flyloc/io/truth.hpp"

#include <gtest/gtest.h>

#include "io_test_util.hpp"

namespace flyloc::io {
namespace {

using flyloc::testing::expect_input_error;
using flyloc::testing::TempDir;

TEST(Truth, RoundTrip) {
  const TempDir dir;
  const std::vector<TruthRow> truth{{1, 1, 0.0, Vec3(0.1, 10, 1.5), Vec3(-1, 1, 0)},
                                    {1, 2, 0.0, Vec3(-3, 1.0 / 3, 0), Vec3(0, 0, 0)},
                                    {2, 1, 0.2, Vec3(-0.1, 10.2, 1.5), Vec3(-1, 1, 1e-17)}};
  write_truth(dir.path("truth.csv"), truth);
  EXPECT_EQ(dir.read("truth.csv"), truth_to_csv(truth));
  const std::string text = dir.read("truth.csv");
  EXPECT_EQ(text.substr(0, text.find('\n')), "frame,id,time_s,x_m,y_m,z_m,vx_mps,vy_mps,vz_mps");
  const auto back = read_truth(dir.path("truth.csv"));
  ASSERT_EQ(back.size(), truth.size());
  for (std::size_t i = 0; i < truth.size(); ++i) {
    EXPECT_EQ(back[i].frame, truth[i].frame);
    EXPECT_EQ(back[i].id, truth[i].id);
    EXPECT_EQ(back[i].time_s, truth[i].time_s);
    EXPECT_EQ(back[i].p_world, truth[i].p_world);
    EXPECT_EQ(back[i].v_world, truth[i].v_world);
  }
}

TEST(Truth, ColumnsByName) {
  const TempDir dir;
  const auto path = dir.write("t.csv",
                              "id,frame,vx_mps,vy_mps,vz_mps,x_m,y_m,z_m,time_s,note\n"
                              "3,7,1,2,3,4,5,6,1.2,hi\n");
  const auto t = read_truth(path);
  ASSERT_EQ(t.size(), 1U);
  EXPECT_EQ(t[0].id, 3);
  EXPECT_EQ(t[0].frame, 7);
  EXPECT_EQ(t[0].time_s, 1.2);
  EXPECT_EQ(t[0].p_world, Vec3(4, 5, 6));
  EXPECT_EQ(t[0].v_world, Vec3(1, 2, 3));
}

TEST(Truth, Errors) {
  const TempDir dir;
  const auto missing =
      dir.write("m.csv", "frame,id,time_s,x_m,y_m,z_m,vx_mps,vy_mps\n1,1,0,0,0,0,0,0\n");
  expect_input_error([&] { (void)read_truth(missing); }, missing, 1, "vz_mps");
  const auto bad =
      dir.write("b.csv", "frame,id,time_s,x_m,y_m,z_m,vx_mps,vy_mps,vz_mps\n1,1,0,0,0,0,0,0,x\n");
  expect_input_error([&] { (void)read_truth(bad); }, bad, 2, "vz_mps");
}

TEST(FalseDetections, Csv) {
  const std::vector<std::pair<int, int>> rows{{3, 1}, {3, 2}, {17, 1}};
  EXPECT_EQ(false_detections_to_csv(rows), "frame,id\n3,1\n3,2\n17,1\n");
  EXPECT_EQ(false_detections_to_csv({}), "frame,id\n");
}

}  // namespace
}  // namespace flyloc::io
