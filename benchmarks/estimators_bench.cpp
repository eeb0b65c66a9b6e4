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

// The same targets as upright objects (1.7 m, standing on the ground) seen as boxes: the size cue.
std::vector<std::vector<Observation>> box_problems(int count) {
  const CameraModel cam = CameraModel::paper(1280, 720, 516.49);
  testing::Geometry g;
  std::mt19937_64 rng(43);
  std::normal_distribution<double> n(0.0, 3.0);
  std::vector<std::vector<Observation>> out;
  const double dirs[5] = {0, 30, 45, 60, 90};
  const double H = 1.7;
  for (int i = 0; i < count; ++i) {
    auto truth = testing::paper_target(g, dirs[i % 5], 10, 1.4, false, 21, 40);
    truth.position.z() = 0.5 * H;
    std::vector<Observation> obs;
    int frame = 1;
    for (const auto& [t, T] : testing::poses(g)) {
      const Vec3 c = truth.position_at(t);
      const auto pc = cam.project(T.inverse() * c);
      const auto pt = cam.project(T.inverse() * (c + 0.5 * H * Vec3::UnitZ()));
      const auto pb = cam.project(T.inverse() * (c - 0.5 * H * Vec3::UnitZ()));
      if (pc && pt && pb) {
        const double top = pt->y() + n(rng), h = pb->y() + n(rng) - top;
        if (auto o = make_observation(cam, T, frame, t, Box{pc->x() + n(rng) - 0.2 * h, top, 0.4 * h, h}, 3.0)) {
          obs.push_back(*o);
        }
      }
      ++frame;
    }
    out.push_back(std::move(obs));
  }
  return out;
}

void run_method(benchmark::State& state, Method m, bool boxes = false) {
  const auto probs = boxes ? box_problems(64) : problems(64);
  std::size_t i = 0;
  int ok = 0;
  long iterations = 0;
  for (auto _ : state) {
    const Estimate e = estimate(m, probs[i++ % probs.size()]);
    ok += e.ok();
    iterations += e.iterations;
    benchmark::DoNotOptimize(e.state.position.data());
  }
  state.counters["ok_fraction"] = benchmark::Counter(ok, benchmark::Counter::kAvgIterations);
  state.counters["iterations"] = benchmark::Counter(double(iterations), benchmark::Counter::kAvgIterations);
}

void BM_Paper(benchmark::State& s) { run_method(s, Method::kPaper); }
void BM_Linear(benchmark::State& s) { run_method(s, Method::kLinear); }
void BM_Mle(benchmark::State& s) { run_method(s, Method::kMle); }
void BM_AutoBearings(benchmark::State& s) { run_method(s, Method::kAuto); }
void BM_AutoBoxes(benchmark::State& s) { run_method(s, Method::kAuto, true); }
void BM_StaticBoxes(benchmark::State& s) { run_method(s, Method::kStatic, true); }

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
BENCHMARK(BM_AutoBearings);
BENCHMARK(BM_AutoBoxes);
BENCHMARK(BM_StaticBoxes);
BENCHMARK(BM_Crlb);

}  // namespace
