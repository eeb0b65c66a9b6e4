// End-to-end: the flags of the cues and methods of issue 10 (docs/cli.md, "localize"): --agl-m,
// --size-prior-m, --ground-slope-deg, the telemetry's agl_m column, and --loss with the
// likelihood methods. A value out of range, or a flag that cannot take effect in the combination
// given, is exit 2 with a message naming the flag, and nothing is written.
#include "e2e_util.hpp"

namespace flyloc::e2e {
namespace {

using Args = std::vector<std::string>;

Args concat(Args a, const Args& b) {
  a.insert(a.end(), b.begin(), b.end());
  return a;
}

/// Exit 2, nothing on stdout, stderr names every one of `names`, and `out` stays empty.
void expect_refused(const Outcome& r, const std::vector<std::string>& names, const std::string& out,
                    const std::string& what) {
  EXPECT_EQ(r.code, 2) << what << "\n" << r;
  EXPECT_TRUE(r.out.empty()) << what << "\n" << r;
  for (const auto& n : names) EXPECT_TRUE(contains(r.err, n)) << what << ": stderr lacks " << n << "\n" << r;
  EXPECT_EQ(entries(out), std::vector<std::string>{}) << what;
}

/// The simulated telemetry.csv with an agl_m column: the camera's height z_m (flat ground at 0),
/// or `bad` in the last row when given.
std::string telemetry_with_agl(const Sandbox& sb, const std::string& sim, const std::string& bad = "") {
  const Table t = Table::read(sim + "/telemetry.csv");
  std::vector<std::string> lines{join(t.header) + ",agl_m"};
  for (std::size_t r = 0; r < t.rows.size(); ++r) {
    const std::string agl = !bad.empty() && r + 1 == t.rows.size() ? bad : t.rows[r][t.column("z_m")];
    lines.push_back(join(t.rows[r]) + "," + agl);
  }
  const std::string path = sb.path("telemetry_agl.csv");
  write_lines(path, lines);
  return path;
}

class CuesCli : public ::testing::Test {
 protected:
  void SetUp() override {
    sim_ = sb_.simulate("paper", 3);
    out_ = sb_.folder("out");
  }
  /// localize of the simulation with `telemetry` (default: its own), `extra` and --out in out/.
  [[nodiscard]] Args localize(const Args& extra, const std::string& telemetry = "") const {
    return concat({"localize", "--camera", sim_ + "/camera.yaml", "--telemetry",
                   telemetry.empty() ? sim_ + "/telemetry.csv" : telemetry, "--detections",
                   sim_ + "/detections.txt", "--out", out_ + "/r.json"},
                  extra);
  }
  void refused(const Args& extra, const std::vector<std::string>& names, const std::string& telemetry = "") {
    expect_refused(sb_.run(localize(extra, telemetry)), names, out_, join(extra, ' '));
  }

  Sandbox sb_;
  std::string sim_, out_;
};

TEST_F(CuesCli, ValuesOutOfRangeNameTheFlag) {
  ASSERT_FALSE(HasFailure());
  for (const std::string bad : {"1.7", "1.7,0", "0,0.1", "-1.7,0.1", "1.7,-0.1", "1.7,nan", "inf,0.1", "a,b",
                                "1.7,0.1,3", "1.7,"}) {
    refused({"--size-prior-m=" + bad}, {"--size-prior-m", "MEAN,SIGMA"});
  }
  for (const std::string bad : {"-1", "nan", "inf", "-inf"}) refused({"--agl-m=" + bad}, {"--agl-m"});
  for (const std::string bad : {"-0.5", "45", "90", "nan", "inf"}) {
    refused({"--agl-m", "30", "--ground-slope-deg=" + bad}, {"--ground-slope-deg"});
  }
  refused({"--method", "nonsense"}, {"--method", "auto", "bearing-angle"});
  for (const std::string bad : {"-1", "nan", "inf"}) refused({"--speed-sigma-mps=" + bad}, {"--speed-sigma-mps"});
  for (const std::string bad : {"-1", "nan", "inf"}) {
    refused({"--velocity-change-sigma-mps=" + bad}, {"--velocity-change-sigma-mps"});
  }
}

// --speed-sigma-mps and --velocity-change-sigma-mps are auto's (the undetected motion of its static
// answers, the undetected velocity change of its moving ones): with another method they cannot take
// effect.
TEST_F(CuesCli, SpeedAndVelocityChangeSigmasNeedAuto) {
  ASSERT_FALSE(HasFailure());
  for (const char* m : {"static", "mle", "ground", "linear"}) {
    refused({"--method", m, "--speed-sigma-mps", "1"}, {"--speed-sigma-mps", "--method auto"});
    refused({"--method", m, "--velocity-change-sigma-mps", "1"}, {"--velocity-change-sigma-mps", "--method auto"});
  }
  const Outcome ok = sb_.run(localize({"--speed-sigma-mps", "0.5", "--velocity-change-sigma-mps", "0.1"}));
  EXPECT_EQ(ok.code, 0) << ok;
}

// --no-manoeuvre-windows turns off auto's manoeuvre test: with another method it cannot take effect.
TEST_F(CuesCli, NoManoeuvreWindowsNeedsAuto) {
  ASSERT_FALSE(HasFailure());
  for (const char* m : {"static", "mle", "ground"}) {
    refused({"--method", m, "--no-manoeuvre-windows"}, {"--no-manoeuvre-windows", "--method auto"});
  }
  const Outcome ok = sb_.run(localize({"--no-manoeuvre-windows"}));
  EXPECT_EQ(ok.code, 0) << ok;
}

TEST_F(CuesCli, CuesOfTheUprightObjectModelNeedAMethodThatUsesThem) {
  ASSERT_FALSE(HasFailure());
  for (const std::string method : {"paper", "stereo", "parallel", "linear", "mle"}) {
    refused({"--method", method, "--agl-m", "30"}, {"--agl-m", method});
    refused({"--method", method, "--size-prior-m", "1.7,0.1"}, {"--size-prior-m", method});
  }
  // --loss is for the likelihood methods: not the closed forms and linear.
  for (const std::string method : {"paper", "stereo", "parallel", "linear"}) {
    refused({"--method", method, "--loss", "huber"}, {"--loss"});
  }
}

TEST_F(CuesCli, GroundSlopeNeedsAGroundCue) {
  ASSERT_FALSE(HasFailure());
  refused({"--ground-slope-deg", "2"}, {"--ground-slope-deg", "--agl-m", "agl_m column"});
  refused({"--method", "ground", "--ground-slope-deg", "2"}, {"--ground-slope-deg"});
}

TEST_F(CuesCli, AglTwiceIsAnError) {
  ASSERT_FALSE(HasFailure());
  const std::string telemetry = telemetry_with_agl(sb_, sim_);
  refused({"--agl-m", "30"}, {"--agl-m", "agl_m column", telemetry}, telemetry);
}

TEST_F(CuesCli, BadAglInTheTelemetryNamesFileLineAndField) {
  ASSERT_FALSE(HasFailure());
  const std::size_t rows = Table::read(sim_ + "/telemetry.csv").rows.size();
  for (const std::string bad : {"-2", "nan", "1e6", "tall"}) {
    const std::string telemetry = telemetry_with_agl(sb_, sim_, bad);
    refused({}, {telemetry + ":" + std::to_string(rows + 1) + ":", "'agl_m'"}, telemetry);
  }
}

// The combinations that take effect run: the ground cue from either source, a size prior, and the
// robust loss with the new methods. (They need the estimators of issue 10.)
TEST_F(CuesCli, AcceptedCombinationsRun) {
  ASSERT_FALSE(HasFailure());
  const std::string telemetry = telemetry_with_agl(sb_, sim_);
  const std::vector<std::pair<Args, std::string>> cases{
      {{}, ""},  // the default method: auto
      {{"--agl-m", "30", "--ground-slope-deg", "0.5"}, ""},
      {{"--ground-slope-deg", "0"}, telemetry},
      {{"--method", "static", "--size-prior-m", "1.7,0.1"}, ""},
      {{"--method", "bearing-angle", "--loss", "huber"}, ""},
      {{"--method", "ground", "--loss", "cauchy", "--loss-scale", "3"}, telemetry},
  };
  for (const auto& [extra, tele] : cases) {
    const Outcome r = sb_.run(localize(extra, tele));
    EXPECT_EQ(r.code, 0) << join(extra, ' ') << "\n" << r;
    if (r.code != 0) continue;
    const Json j = Json::parse(read_text(out_ + "/r.json"));
    const Json& t = j.at("targets").at(0);
    for (const char* key : {"model", "cues", "size_m", "rejected_frames", "fit", "covariance_first_order"}) {
      EXPECT_TRUE(t.contains(key)) << key << " " << join(extra, ' ');
    }
    if (extra.empty()) {
      EXPECT_EQ(t.at("method"), "auto");
    }
  }
}

TEST_F(CuesCli, HelpListsTheMethodsAndFlags) {
  const Outcome r = sb_.run({"localize", "--help"});
  EXPECT_EQ(r.code, 0) << r;
  for (const char* s : {"auto", "static", "bearing-angle", "ground", "--agl-m", "--size-prior-m",
                        "--ground-slope-deg"}) {
    EXPECT_TRUE(contains(r.out, s)) << s << "\n" << r;
  }
}

}  // namespace
}  // namespace flyloc::e2e
