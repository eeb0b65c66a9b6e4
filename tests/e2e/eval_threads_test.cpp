// `flyloc eval paper|families|cases --threads N` on the real binary: the output is the same bytes
// for any N (docs/cli.md, "eval paper"), and a negative N is exit 2 naming --threads.
#include "e2e_util.hpp"

#ifndef FLYLOC_KITTI_DEV_DIR
#error "FLYLOC_KITTI_DEV_DIR must name the KITTI dev cases (set by tests/CMakeLists.txt)"
#endif

namespace flyloc::e2e {
namespace {

std::vector<std::string> with_threads(std::vector<std::string> args, const std::string& threads) {
  args.push_back("--threads");
  args.push_back(threads);
  return args;
}

void expect_same_bytes_for_any_thread_count(const std::vector<std::string>& args) {
  Sandbox sb;
  const Outcome one = sb.run(with_threads(args, "1"));
  ASSERT_EQ(one.code, 0) << one;
  ASSERT_FALSE(one.out.empty()) << one;
  for (const char* threads : {"2", "3"}) {
    const Outcome many = sb.run(with_threads(args, threads));
    ASSERT_EQ(many.code, 0) << many;
    EXPECT_EQ(many.out, one.out) << threads << " threads";
  }
}

TEST(EvalThreads, PaperJsonIsTheSameBytesForAnyThreadCount) {
  expect_same_bytes_for_any_thread_count({"eval", "paper", "--trials", "4", "--seed", "3", "--json"});
}

TEST(EvalThreads, FamiliesJsonIsTheSameBytesForAnyThreadCount) {
  expect_same_bytes_for_any_thread_count(
      {"eval", "families", "--families", "false-detections,descending-p30-a20", "--trials", "4", "--json"});
}

TEST(EvalThreads, CasesJsonIsTheSameBytesForAnyThreadCount) {
  expect_same_bytes_for_any_thread_count(
      {"eval", "cases", FLYLOC_KITTI_DEV_DIR, "--limit", "8", "--synthetic-control", "--json"});
}

TEST(EvalThreads, NegativeThreadsExitTwoNamingTheFlag) {
  Sandbox sb;
  const std::vector<std::vector<std::string>> commands{
      {"eval", "paper", "--trials", "1"},
      {"eval", "families", "--families", "turn", "--trials", "1"},
      {"eval", "cases", FLYLOC_KITTI_DEV_DIR, "--limit", "1"}};
  for (const auto& args : commands) {
    const Outcome bad = sb.run(with_threads(args, "-1"));
    EXPECT_EQ(bad.code, 2) << bad;
    EXPECT_TRUE(contains(bad.err, "--threads")) << bad;
    EXPECT_TRUE(bad.out.empty()) << bad;
  }
  const Outcome help = sb.run({"eval", "paper", "--help"});
  EXPECT_EQ(help.code, 0) << help;
  EXPECT_TRUE(contains(help.out, "--threads")) << help;
}

}  // namespace
}  // namespace flyloc::e2e
