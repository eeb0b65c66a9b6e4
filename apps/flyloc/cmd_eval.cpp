// flyloc eval paper: the paper's evaluation as a seeded Monte Carlo.
// flyloc eval families: every method on families of simulated flights, with the CRLB.
// flyloc eval cases: localize on a folder of labelled cases, compared with their truth.
#include <CLI/CLI.hpp>
#include <cstdio>
#include <cstdint>
#include <filesystem>
#include <fmt/format.h>
#include <memory>
#include <optional>

#include "common.hpp"
#include "flyloc/core/error.hpp"
#include "flyloc/eval/case_eval.hpp"
#include "flyloc/eval/family_eval.hpp"
#include "flyloc/eval/paper_eval.hpp"
#include "flyloc/io/atomic_file.hpp"
#include "flyloc/report/html.hpp"

namespace flyloc::cli {
namespace {

struct EvalArgs {
  eval::PaperEvalOptions opt;
  bool json = false;
  std::string out, report;
};

void run(EvalArgs& a) {
  check_valid(a.opt.validate(), {{"trials", "--trials"}, {"pixel_sigma", "--pixel-sigma"}, {"depth_m", "--depth-m"},
                                 {"speed_mps", "--speed-mps"}, {"wind_mps", "--wind-mps"},
                                 {"gust_sigma_mps", "--gust-mps"}, {"threads", "--threads"}});
  // A folder that does not exist fails now, not after minutes of trials.
  check_output_files({{"--out", a.out}, {"--report", a.report}});
  Progress progress("eval paper");
  a.opt.progress = [&progress](int done, int total) { progress.update(done, total); };
  const auto result = eval::run_paper_eval(a.opt);
  const std::string text = a.json ? eval::to_json(result) : eval::to_markdown(result);
  io::OutputTransaction files;  // --out and --report appear together or not at all
  if (!a.out.empty()) files.add(a.out, text);
  if (!a.report.empty()) files.add(a.report, report::eval_report_html(result));
  files.commit();
  if (a.out.empty()) std::fputs(text.c_str(), stdout);
}

struct FamiliesArgs {
  eval::FamilyEvalOptions opt;
  std::string families;  // comma-separated; empty: all
  bool json = false;
  std::string out;
};

void run_families(FamiliesArgs& a) {
  a.opt.families.clear();
  if (!a.families.empty()) a.opt.families = split_commas(a.families);
  check_valid(a.opt.validate(), {{"trials", "--trials"}, {"pixel_sigma", "--pixel-sigma"}, {"families", "--families"},
                               {"threads", "--threads"}});
  check_output_files({{"--out", a.out}});
  Progress progress("eval families");
  a.opt.progress = [&progress](int done, int total) { progress.update(done, total); };
  const auto result = eval::run_family_eval(a.opt);
  const std::string text = a.json ? eval::to_json(result) : eval::to_markdown(result);
  io::OutputTransaction files;
  if (!a.out.empty()) files.add(a.out, text);
  files.commit();
  if (a.out.empty()) std::fputs(text.c_str(), stdout);
}

struct CasesArgs {
  std::string dir, glob;
  std::optional<int> limit;
  EstimateFlags est;
  bool synthetic_control = false;
  std::uint64_t seed = 1;
  int threads = 0;
  bool json = false;
  std::string out, report;
};

void run_cases(const CasesArgs& a, const CLI::App& c) {
  eval::CaseEvalOptions opt;
  opt.localize = localize_options(a.est, c);
  opt.cases_glob = a.glob;
  opt.limit = a.limit;
  opt.threads = a.threads;
  if (a.synthetic_control) opt.synthetic_control = eval::SyntheticControlOptions{.seed = a.seed};
  check_valid(opt.validate(), {{"limit", "--limit"}, {"threads", "--threads"}});
  check_output_files({{"--out", a.out}, {"--report", a.report}});
  Progress progress("eval cases");
  opt.progress = [&progress](int done, int total) { progress.update(done, total); };
  const auto result = eval::run_case_eval(a.dir, opt);
  const std::string text = a.json ? eval::to_json(result) : eval::to_markdown(result);
  io::OutputTransaction files;  // --out and --report appear together or not at all
  if (!a.out.empty()) files.add(a.out, text);
  if (!a.report.empty()) files.add(a.report, report::case_eval_report_html(result));
  files.commit();
  if (a.out.empty()) std::fputs(text.c_str(), stdout);
}

// --threads: the results are the same for any count, so the outputs do not record it.
void add_threads_option(CLI::App& c, int& threads, const char* what) {
  c.add_option("--threads", threads,
               fmt::format("run the {} on this many threads, 0: every core (the output is the same for any count)",
                           what))
      ->capture_default_str();
}

}  // namespace

void add_eval(CLI::App& app) {
  auto* e = app.add_subcommand("eval", "Evaluations");
  e->require_subcommand(1);
  auto a = std::make_shared<EvalArgs>();
  auto* c = e->add_subcommand("paper", "The paper's evaluation (Tables 2-8) as a Monte Carlo");
  c->add_option("--trials", a->opt.trials, "trials per case")->capture_default_str();
  c->add_option("--seed", a->opt.seed, "random seed")->capture_default_str();
  c->add_option("--pixel-sigma", a->opt.pixel_sigma, "detection noise, px")->capture_default_str();
  c->add_option("--depth-m", a->opt.depth_m, "depth of the moving target at frame 21")->capture_default_str();
  c->add_option("--speed-mps", a->opt.speed_mps, "speed of the moving target")->capture_default_str();
  c->add_option("--wind-mps", a->opt.wind_mps, "tail wind along the flight line for the wind rows, m/s")
      ->capture_default_str();
  c->add_option("--gust-mps", a->opt.gust_sigma_mps, "gusts of the wind rows, 1 sigma per axis, m/s")
      ->capture_default_str();
  add_threads_option(*c, a->opt.threads, "trials");
  c->add_flag("--brief", a->opt.brief_profile, "the AR.Drone's 11.11 m/s profile instead of the paper's");
  c->add_flag("--json", a->json, "JSON instead of markdown");
  c->add_option("--out", a->out, "write to this file instead of stdout");
  c->add_option("--report", a->report, "also write an HTML report with plots (docs/report.md)");
  c->callback([a] { run(*a); });

  auto fa = std::make_shared<FamiliesArgs>();
  auto* fc = e->add_subcommand("families", "Every method on families of simulated flights (constant speed with and "
                                           "without cues, box noise, false boxes, a turn, forward and descending "
                                           "flights), with the CRLB of each method's model");
  fc->add_option("--families", fa->families,
                 "comma-separated families (default: all): " + [] {
                   std::string l;
                   // ", ": a line break may fall between names (the man page, a narrow terminal).
                   for (const auto& n : eval::family_names()) l += (l.empty() ? "" : ", ") + n;
                   return l;
                 }());
  fc->add_option("--trials", fa->opt.trials, "trials per family")->capture_default_str();
  fc->add_option("--seed", fa->opt.seed, "random seed")->capture_default_str();
  fc->add_option("--pixel-sigma", fa->opt.pixel_sigma, "detection noise, px")->capture_default_str();
  add_threads_option(*fc, fa->opt.threads, "trials");
  fc->add_flag("--json", fa->json, "JSON instead of markdown");
  fc->add_option("--out", fa->out, "write to this file instead of stdout");
  fc->callback([fa] { run_families(*fa); });

  auto b = std::make_shared<CasesArgs>();
  auto* k = e->add_subcommand("cases", "Localize every labelled case of a folder and compare with the truth "
                                       "(docs/formats.md, \"Labelled cases\")");
  k->add_option("DIR", b->dir, "folder of case folders (camera.yaml, telemetry.csv, detections.csv, truth.json)")
      ->required();
  k->add_option("--cases", b->glob, "only the case folders whose name matches this glob, e.g. '0011_*'");
  k->add_option("--limit", b->limit, "at most this many cases (the first in name order)");
  add_estimate_flags(*k, b->est);
  auto* control = k->add_flag("--synthetic-control", b->synthetic_control,
                              "the synthetic control: each case's geometry with data drawn from the estimator's "
                              "model, scored against the model trajectory (docs/formats.md)");
  k->add_option("--seed", b->seed, "random seed of the synthetic control")->capture_default_str()->needs(control);
  add_threads_option(*k, b->threads, "cases");
  k->add_flag("--json", b->json, "JSON (groups and every case) instead of markdown");
  k->add_option("--out", b->out, "write to this file instead of stdout");
  k->add_option("--report", b->report, "also write an HTML report with plots (docs/report.md)");
  k->callback([b, k] { with_field_flags({{"at_frame", "--at-frame"}}, [&] { run_cases(*b, *k); }); });
}

}  // namespace flyloc::cli
