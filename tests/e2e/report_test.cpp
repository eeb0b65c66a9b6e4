// End-to-end: reports from `demo`, `eval` and `report`, loaded in headless Chromium (no console
// errors, key elements present, a screenshot); bad input; progress bars only on a terminal.
// FLYLOC_UPDATE_GOLDEN=1 also copies the screenshots to docs/images/ for the README.
#include <fcntl.h>
#include <stdlib.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>

#include "e2e_util.hpp"
#include "support/require_installed.hpp"

namespace flyloc::e2e {
namespace {

constexpr const char* kChromium = "/usr/bin/chromium";

bool update_golden() {
  const char* u = std::getenv("FLYLOC_UPDATE_GOLDEN");
  return u && std::string(u) == "1";
}

/// What headless Chromium made of a page: the DOM after load, its log and a screenshot.
struct Page {
  std::string dom, log;
  fs::path screenshot;
};

// Runs Chromium twice (DOM dump with logging, then the screenshot), each with a fresh profile.
Page load_in_chromium(const Sandbox& box, const std::string& html, const std::string& name) {
  Page p;
  const auto run = [&](const std::string& mode, const fs::path& out, const fs::path& err) {
    std::string profile = (box.root() / ("chromium-XXXXXX")).string();
    if (!mkdtemp(profile.data())) ADD_FAILURE() << "mkdtemp failed";
    const std::string cmd = "timeout 120 " + shell_quote(kChromium) +
                            " --headless --no-sandbox --disable-gpu --no-first-run --disable-background-networking"
                            " --disable-component-update --disable-sync --disable-dev-shm-usage --hide-scrollbars"
                            " --user-data-dir=" +
                            shell_quote(profile) + " " + mode + " " + shell_quote("file://" + html) + " >" +
                            shell_quote(out.string()) + " 2>" + shell_quote(err.string()) + " </dev/null";
    const int status = std::system(cmd.c_str());
    EXPECT_TRUE(status != -1 && WIFEXITED(status) && WEXITSTATUS(status) == 0) << cmd;
  };
  run("--enable-logging=stderr --v=0 --dump-dom", box.root() / (name + ".dom"), box.root() / (name + ".log"));
  p.dom = read_text(box.root() / (name + ".dom"));
  p.log = read_text(box.root() / (name + ".log"));
  p.screenshot = box.root() / (name + ".png");
  run("--screenshot=" + shell_quote(p.screenshot.string()) + " --window-size=1280,2000", box.root() / (name + ".out"),
      box.root() / (name + ".err"));
  return p;
}

// The page ran its scripts (data-ready), recorded no error, and the browser logged no console
// message (the report writes none, so any is an error or a warning).
void expect_clean_load(const Page& p) {
  EXPECT_TRUE(contains(p.dom, "data-ready=\"1\"")) << "the report's script did not run";
  EXPECT_FALSE(contains(p.dom, "data-errors=")) << p.dom.substr(0, 400);
  EXPECT_TRUE(contains(p.dom, "data-load-ms=\""));
  std::istringstream log(p.log);
  for (std::string line; std::getline(log, line);) {
    EXPECT_FALSE(contains(line, ":CONSOLE") || contains(line, "Uncaught")) << line;
  }
  const std::string png = read_text(p.screenshot);
  ASSERT_GT(png.size(), 8u) << "no screenshot";
  EXPECT_EQ(png.substr(1, 3), "PNG");
}

// Load time as the page measured it (performance.now() at the load event), for the log only.
std::string load_ms(const std::string& dom) {
  const auto at = dom.find("data-load-ms=\"");
  return at == std::string::npos ? "?" : dom.substr(at + 14, dom.find('"', at + 14) - at - 14);
}

void keep_screenshot(const Page& p, const std::string& name) {
  if (update_golden()) fs::copy_file(p.screenshot, fs::path(FLYLOC_SOURCE_DIR) / "docs/images" / name,
                                     fs::copy_options::overwrite_existing);
}

#define SKIP_WITHOUT_CHROMIUM() FLYLOC_REQUIRE_INSTALLED(kChromium, "chromium")

TEST(ReportE2E, DemoReportLoadsInChromium) {
  SKIP_WITHOUT_CHROMIUM();
  Sandbox box;
  const std::string html = box.path("demo.html");
  const Outcome r = box.run({"demo", "--out", box.path("demo"), "--report", html});
  ASSERT_EQ(r.code, 0) << r;
  ASSERT_TRUE(fs::exists(html));
  EXPECT_LT(fs::file_size(html), 5u * 1024 * 1024) << "the 40-frame 720p demo report must stay under 5 MB";
  const Page p = load_in_chromium(box, html, "demo");
  expect_clean_load(p);
  for (const char* k : {"class=\"topdown\"", "class=\"legend\"", "class=\"kv target-table\"", "class=\"methods\"",
                        "class=\"plot residuals\"", "class=\"timeline\"", "class=\"north\"", "class=\"ellipse95\""}) {
    EXPECT_TRUE(contains(p.dom, k)) << k;
  }
  std::size_t frames = 0;
  for (auto at = p.dom.find("<figure class=\"frame"); at != std::string::npos; at = p.dom.find("<figure class=\"frame", at + 1)) ++frames;
  EXPECT_EQ(frames, 40u);
  ::testing::Test::RecordProperty("demo_report_bytes", std::to_string(fs::file_size(html)));
  ::testing::Test::RecordProperty("demo_report_load_ms", load_ms(p.dom));
  keep_screenshot(p, "report-demo.png");

  // The same from the files the demo wrote, through `flyloc report`.
  const std::string d = box.path("demo");
  const std::string from_files = box.path("from-files.html");
  const Outcome rr = box.run({"report", "--result", d + "/result.json", "--telemetry", d + "/telemetry.csv", "--camera",
                              d + "/camera.yaml", "--detections", d + "/detections.txt", "--true-boxes",
                              d + "/true_boxes.txt", "--truth", d + "/truth.csv", "--frames", d + "/frames/*.jpg",
                              "--out", from_files});
  ASSERT_EQ(rr.code, 0) << rr;
  EXPECT_TRUE(rr.err.empty()) << "no progress bar when stderr is not a terminal: " << rr.err;
  const std::string text = read_text(from_files);
  EXPECT_TRUE(contains(text, "class='topdown'"));
  EXPECT_TRUE(contains(text, "depth error (the paper&#39;s metric)"));
  std::size_t thumbs = 0;
  for (auto at = text.find("data:image/jpeg;base64,"); at != std::string::npos; at = text.find("data:image/jpeg;base64,", at + 1)) ++thumbs;
  EXPECT_EQ(thumbs, 40u);
}

TEST(ReportE2E, EvalReportLoadsInChromium) {
  SKIP_WITHOUT_CHROMIUM();
  Sandbox box;
  const std::string html = box.path("eval.html");
  const Outcome r = box.run({"eval", "paper", "--trials", "40", "--report", html});
  ASSERT_EQ(r.code, 0) << r;
  EXPECT_TRUE(contains(r.out, "## Moving target"));  // the markdown still goes to stdout
  const Page p = load_in_chromium(box, html, "eval");
  expect_clean_load(p);
  for (const char* k : {"class=\"plot eval-position\"", "class=\"plot eval-depth\"", "class=\"plot eval-stationary\"",
                        "class=\"legend\"", "class=\"eval-moving\"", "class=\"eval-roll\"", "class=\"eval-wind\"", "class=\"eval-stationary\"",
                        "CRLB, all frames", "published"}) {
    EXPECT_TRUE(contains(p.dom, k)) << k;
  }
  keep_screenshot(p, "report-eval.png");
}

// report draws a result with the pixel noise it was computed with, without being told again.
TEST(ReportE2E, TheResultsOwnPixelNoiseWithoutTheFlag) {
  Sandbox box;
  const std::string sim = box.simulate("paper", 3);
  ASSERT_EQ(box.run({"localize", "--camera", sim + "/camera.yaml", "--telemetry", sim + "/telemetry.csv",
                     "--detections", sim + "/detections.txt", "--pixel-sigma", "2", "--out", box.path("result.json"),
                     "--quiet"})
                .code,
            0);
  EXPECT_TRUE(contains(read_text(box.path("result.json")), "\"pixel_sigma_px\": 2.0"));
  std::vector<std::string> args{"report", "--result", box.path("result.json"), "--telemetry", sim + "/telemetry.csv",
                                "--camera", sim + "/camera.yaml", "--detections", sim + "/detections.txt", "--out",
                                box.path("r.html")};
  const Outcome r = box.run(args);
  ASSERT_EQ(r.code, 0) << r;
  const std::string html = read_text(box.path("r.html"));
  EXPECT_TRUE(contains(html, "±2σ = ±4.0 px"));
  EXPECT_TRUE(contains(html, "assumed: method auto, pixel noise 2.00 px"));
}

TEST(ReportE2E, ReportIsDeterministic) {
  Sandbox box;
  const std::string sim = box.simulate("paper", 3);
  ASSERT_EQ(box.run({"localize", "--camera", sim + "/camera.yaml", "--telemetry", sim + "/telemetry.csv",
                     "--detections", sim + "/detections.txt", "--out", box.path("result.json"), "--quiet"})
                .code,
            0);
  std::vector<std::string> args{"report", "--result", box.path("result.json"), "--telemetry", sim + "/telemetry.csv",
                                "--camera", sim + "/camera.yaml", "--detections", sim + "/detections.txt", "--truth",
                                sim + "/truth.csv", "--out"};
  auto a = args, b = args;
  a.push_back(box.path("a.html"));
  b.push_back(box.path("b.html"));
  ASSERT_EQ(box.run(a).code, 0);
  ASSERT_EQ(box.run(b).code, 0);
  EXPECT_EQ(read_text(box.path("a.html")), read_text(box.path("b.html")));
}

TEST(ReportE2E, BadInputExits2AndWritesNothing) {
  Sandbox box;
  const std::string out = box.path("r.html");
  Outcome r = box.run({"report", "--result", box.path("missing.json"), "--out", out});
  EXPECT_EQ(r.code, 2) << r;
  EXPECT_TRUE(contains(r.err, "missing.json")) << r;
  write_text(box.path("bad.json"), "{\"schema\": \"flyloc.localization/1\", \"targets\": [");
  r = box.run({"report", "--result", box.path("bad.json"), "--out", out});
  EXPECT_EQ(r.code, 2) << r;
  const std::string sim = box.simulate("paper", 1);
  ASSERT_EQ(box.run({"localize", "--camera", sim + "/camera.yaml", "--telemetry", sim + "/telemetry.csv",
                     "--detections", sim + "/detections.txt", "--out", box.path("result.json"), "--quiet"})
                .code,
            0);
  r = box.run({"report", "--result", box.path("result.json"), "--telemetry", sim + "/telemetry.csv", "--detections",
               sim + "/detections.txt", "--out", out});
  EXPECT_EQ(r.code, 2) << r;
  EXPECT_TRUE(contains(r.err, "--camera")) << r;
  r = box.run({"report", "--result", box.path("result.json"), "--truth", box.path("nope.csv"), "--out", out});
  EXPECT_EQ(r.code, 2) << r;
  EXPECT_FALSE(fs::exists(out));
  r = box.run({"eval", "paper", "--trials", "1", "--report", box.path("no/such/dir/e.html")});
  EXPECT_EQ(r.code, 2) << r;
  EXPECT_TRUE(contains(r.err, "--report")) << r;
  EXPECT_EQ(entries(box.root()), (std::vector<std::string>{".capture", "bad.json", "result.json", "sim"}));
}

/// Runs flyloc with stderr on a pseudo-terminal (stdout to a file); returns what the terminal got.
std::string run_on_terminal(const Sandbox& box, const std::vector<std::string>& args, int* code) {
  const int master = posix_openpt(O_RDWR | O_NOCTTY);
  if (master < 0 || grantpt(master) != 0 || unlockpt(master) != 0) {
    ADD_FAILURE() << "no pseudo-terminal";
    return {};
  }
  const std::string slave = ptsname(master);
  const std::string out = (box.root() / ".capture" / "tty-stdout").string();
  const pid_t pid = fork();
  if (pid == 0) {
    setsid();
    const int s = open(slave.c_str(), O_RDWR);
    const int o = open(out.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    const int in = open("/dev/null", O_RDONLY);
    if (s < 0 || o < 0 || in < 0 || chdir(box.root().c_str()) != 0) _exit(127);
    dup2(in, 0);
    dup2(o, 1);
    dup2(s, 2);
    std::vector<char*> argv{const_cast<char*>(FLYLOC_BINARY)};
    for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    execv(FLYLOC_BINARY, argv.data());
    _exit(127);
  }
  std::string seen;
  char buf[4096];
  while (true) {  // until the child closes the terminal (EIO)
    const ssize_t n = read(master, buf, sizeof buf);
    if (n > 0) seen.append(buf, static_cast<std::size_t>(n));
    else if (n < 0 && errno == EINTR) continue;
    else break;
  }
  int status = 0;
  waitpid(pid, &status, 0);
  close(master);
  *code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return seen;
}

TEST(ReportE2E, EvalProgressBarOnlyOnATerminal) {
  Sandbox box;
  int code = -1;
  const std::string tty = run_on_terminal(box, {"eval", "paper", "--trials", "60", "--out", box.path("e.md")}, &code);
  EXPECT_EQ(code, 0);
  EXPECT_TRUE(contains(tty, "eval paper [")) << tty;
  EXPECT_TRUE(contains(tty, "100% (540/540)")) << tty;
  const Outcome r = box.run({"eval", "paper", "--trials", "60", "--out", box.path("e2.md")});
  EXPECT_EQ(r.code, 0) << r;
  EXPECT_EQ(r.err, "") << "stderr is a file here: no progress bar";
}

TEST(ReportE2E, LocalizeFromImagesProgressBarOnlyOnATerminal) {
  Sandbox box;
  const Outcome rendered = box.run({"render", "--out", box.path("flight"), "--quiet"});
  ASSERT_EQ(rendered.code, 0) << rendered;
  const std::string f = box.path("flight");
  const std::vector<std::string> args{"localize", "--camera", f + "/camera.yaml", "--telemetry", f + "/telemetry.csv",
                                      "--images", f + "/frames/frame_00000*.png", "--target", "auto", "--out"};
  auto tty_args = args, file_args = args;
  tty_args.push_back(box.path("r1.json"));
  file_args.push_back(box.path("r2.json"));
  int code = -1;
  const std::string tty = run_on_terminal(box, tty_args, &code);
  EXPECT_EQ(code, 0) << tty;
  EXPECT_TRUE(contains(tty, "100%")) << tty;
  const Outcome r = box.run(file_args);
  EXPECT_EQ(r.code, 0) << r;
  EXPECT_EQ(r.err, "") << "stderr is a file here: no progress bar";
}

}  // namespace
}  // namespace flyloc::e2e
