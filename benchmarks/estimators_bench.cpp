// Per-target cost of the estimators on the paper's 40-frame problem (3 px noise, seeded).
#include <benchmark/benchmark.h>

#include <random>

#include "flyloc/estimation/crlb.hpp"
#include "flyloc/estimation/estimators.hpp"
#include "support/paper_geometry.hpp"

namespace {

using namespace flyloc;

std::vector<std::vector<Observation>> problems(int count) {
  const CameraModel cam = CameraModel::paper(1280, 720, 516.49);
  testing::Geometry g;
  std::mt19937_64 rng(42);
  std::vector<std::vector<Observation>> out;
  const double dirs[5] = {0, 30, 45, 60, 90};
  for (int i = 0; i < count; ++i) {
    const auto truth = testing::paper_target(g, dirs[i % 5], 10, 1.4, false, 21, 40);
    out.push_back(testing::observe(g, truth, cam, 3.0, &rng));
  }
  return out;
}

void run_method(benchmark::State& state, Method m) {
  const auto probs = problems(64);
  std::size_t i = 0;
  int ok = 0;
  for (auto _ : state) {
    const Estimate e = estimate(m, probs[i++ % probs.size()]);
    ok += e.ok();
    benchmark::DoNotOptimize(e.state.position.data());
  }
  state.counters["ok_fraction"] = benchmark::Counter(ok, benchmark::Counter::kAvgIterations);
}

void BM_Paper(benchmark::State& s) { run_method(s, Method::kPaper); }
void BM_Linear(benchmark::State& s) { run_method(s, Method::kLinear); }
void BM_Mle(benchmark::State& s) { run_method(s, Method::kMle); }

void BM_Crlb(benchmark::State& state) {
  const auto probs = problems(1);
  testing::Geometry g;
  const auto truth = testing::paper_target(g, 45, 10, 1.4, false, 21, 40);
  for (auto _ : state) {
    auto c = crlb(truth, probs[0]);
    benchmark::DoNotOptimize(c);
  }
}

BENCHMARK(BM_Paper);
BENCHMARK(BM_Linear);
BENCHMARK(BM_Mle);
BENCHMARK(BM_Crlb);

}  // namespace
