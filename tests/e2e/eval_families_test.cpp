// flyloc eval families on the real binary (docs/cli.md, "eval families").
#include "e2e_util.hpp"

namespace flyloc::e2e {
namespace {

TEST(EvalFamilies, MarkdownHasTheFamiliesAndTheirMethods) {
  Sandbox sb;
  const std::vector<std::string> args{"eval",     "families", "--families",
                                      "constant-speed,false-detections,descending-p45-a50",
                                      "--trials", "3",        "--seed",     "1"};
  const Outcome r = sb.run(args);
  ASSERT_EQ(r.code, 0) << r;
  EXPECT_TRUE(contains(r.out, "3 trials")) << r;
  for (const char* family : {"constant-speed", "false-detections", "descending-p45-a50"}) {
    for (const char* method : {"paper", "linear", "mle", "static", "bearing-angle", "auto"}) {
      const std::string row = std::string("| ") + family + " | " + method + " |";
      EXPECT_TRUE(contains(r.out, row)) << row << "\n" << r;
    }
  }
  EXPECT_TRUE(contains(r.out, "| descending-p45-a50 | ground |")) << r;
  EXPECT_FALSE(contains(r.out, "| constant-speed | ground |")) << r;  // no agl: no ground row
  EXPECT_TRUE(contains(r.out, "| false-detections | mle+cauchy |")) << r;
  EXPECT_FALSE(contains(r.out, "| turn |")) << r;
  EXPECT_EQ(sb.run(args).out, r.out);  // seeded
}

TEST(EvalFamilies, JsonToAFile) {
  Sandbox sb;
  const std::string dir = sb.folder("out");
  const Outcome r =
      sb.run({"eval", "families", "--families", "turn", "--trials", "2", "--json", "--out", dir + "/f.json"});
  ASSERT_EQ(r.code, 0) << r;
  EXPECT_TRUE(r.out.empty()) << r;
  const Json j = Json::parse(read_text(dir + "/f.json"));
  EXPECT_EQ(j.at("schema"), "flyloc.eval.families/1");
  EXPECT_EQ(j.at("options").at("trials"), 2);
  ASSERT_EQ(j.at("families").size(), 1u);
  EXPECT_EQ(j.at("families")[0].at("name"), "turn");
  EXPECT_EQ(j.at("families")[0].at("methods").size(), 6u);
}

TEST(EvalFamilies, BadOptionsExitTwoNamingTheFlag) {
  Sandbox sb;
  const Outcome bad = sb.run({"eval", "families", "--families", "turn,spiral", "--trials", "1"});
  EXPECT_EQ(bad.code, 2) << bad;
  EXPECT_TRUE(contains(bad.err, "--families")) << bad;
  EXPECT_TRUE(contains(bad.err, "spiral")) << bad;
  EXPECT_TRUE(contains(bad.err, "constant-speed-size-prior")) << bad;  // lists the names
  EXPECT_TRUE(bad.out.empty()) << bad;
  const Outcome zero = sb.run({"eval", "families", "--trials", "0"});
  EXPECT_EQ(zero.code, 2) << zero;
  EXPECT_TRUE(contains(zero.err, "--trials")) << zero;
  const Outcome sigma = sb.run({"eval", "families", "--pixel-sigma", "0"});
  EXPECT_EQ(sigma.code, 2) << sigma;
  EXPECT_TRUE(contains(sigma.err, "--pixel-sigma")) << sigma;
  const Outcome help = sb.run({"eval", "families", "--help"});
  EXPECT_EQ(help.code, 0) << help;
  for (const char* flag : {"--families", "--trials", "--seed", "--pixel-sigma", "--json", "--out"}) {
    EXPECT_TRUE(contains(help.out, flag)) << flag << "\n" << help;
  }
}

}  // namespace
}  // namespace flyloc::e2e
