// flyloc eval paper: the paper's evaluation as a seeded Monte Carlo.
#include <CLI/CLI.hpp>
#include <cstdio>
#include <memory>

#include "common.hpp"
#include "flyloc/core/error.hpp"
#include "flyloc/eval/paper_eval.hpp"
#include "flyloc/io/atomic_file.hpp"

namespace flyloc::cli {
namespace {

struct EvalArgs {
  eval::PaperEvalOptions opt;
  bool json = false;
  std::string out;
};

void run(EvalArgs& a) {
  if (const auto bad = a.opt.validate(); !bad.empty()) throw InputError(bad);
  Progress progress("eval paper");
  a.opt.progress = [&progress](int done, int total) { progress.update(done, total); };
  const auto result = eval::run_paper_eval(a.opt);
  const std::string text = a.json ? eval::to_json(result) : eval::to_markdown(result);
  if (a.out.empty()) {
    std::fputs(text.c_str(), stdout);
  } else {
    io::write_file_atomic(a.out, text);
  }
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
  c->add_flag("--brief", a->opt.brief_profile, "the AR.Drone's 11.11 m/s profile instead of the paper's");
  c->add_flag("--json", a->json, "JSON instead of markdown");
  c->add_option("--out", a->out, "write to this file instead of stdout");
  c->callback([a] { run(*a); });
}

}  // namespace flyloc::cli
