// flyloc.eval_families and flyloc.eval_paper: the evaluations `flyloc eval families|paper` run,
// their tables as the JSON those commands write with --json.
#include <pybind11/stl.h>

#include <cstdint>
#include <string>

#include "bindings.hpp"
#include "common.hpp"
#include "flyloc/eval/family_eval.hpp"
#include "flyloc/eval/paper_eval.hpp"

namespace flyloc::python {
namespace {

std::string eval_families(const py::kwargs& kwargs) {
  Kwargs k("eval_families", kwargs);
  eval::FamilyEvalOptions opt;
  if (const auto f = k.opt<std::vector<std::string>>("families")) opt.families = *f;
  opt.trials = k.req<int>("trials");
  opt.seed = k.req<std::uint64_t>("seed");
  opt.pixel_sigma = k.req<double>("pixel_sigma");
  opt.threads = k.req<int>("threads");
  const py::object progress = k.get("progress");
  k.finish();
  check_valid(opt.validate(),
              {{"trials", "trials"}, {"pixel_sigma", "pixel_sigma"}, {"families", "families"}, {"threads", "threads"}},
              k.function());
  opt.progress = progress_of(progress);
  py::gil_scoped_release nogil;
  return eval::to_json(eval::run_family_eval(opt));
}

std::string eval_paper(const py::kwargs& kwargs) {
  Kwargs k("eval_paper", kwargs);
  eval::PaperEvalOptions opt;
  opt.trials = k.req<int>("trials");
  opt.seed = k.req<std::uint64_t>("seed");
  opt.pixel_sigma = k.req<double>("pixel_sigma");
  opt.depth_m = k.req<double>("depth_m");
  opt.speed_mps = k.req<double>("speed_mps");
  opt.wind_mps = k.req<double>("wind_mps");
  opt.gust_sigma_mps = k.req<double>("gust_mps");
  opt.brief_profile = k.req<bool>("brief");
  opt.threads = k.req<int>("threads");
  const py::object progress = k.get("progress");
  k.finish();
  check_valid(opt.validate(),
              {{"trials", "trials"}, {"pixel_sigma", "pixel_sigma"}, {"depth_m", "depth_m"}, {"speed_mps", "speed_mps"},
               {"wind_mps", "wind_mps"}, {"gust_sigma_mps", "gust_mps"}, {"threads", "threads"}},
              k.function());
  opt.progress = progress_of(progress);
  py::gil_scoped_release nogil;
  return eval::to_json(eval::run_paper_eval(opt));
}

}  // namespace

void bind_eval(py::module_& m) {
  m.def("eval_families", &eval_families, "eval_families(**keywords) -> JSON text: call flyloc.eval_families.");
  m.def("eval_paper", &eval_paper, "eval_paper(**keywords) -> JSON text: call flyloc.eval_paper.");
  m.def("family_names", &eval::family_names, "The names of the evaluation families, in the order they run.");
}

}  // namespace flyloc::python
