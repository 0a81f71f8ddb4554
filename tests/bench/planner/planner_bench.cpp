// Demo generation speed with both cameras rendered: demos per second per core, Ipopt time per
// stage kind (median, p90), episode length, attempts, and the projected 320-demo dataset time.
// Usage: planner_bench [demos_per_tuple] (16 pick_place_press tuples, default 3 each).
#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <map>
#include <vector>

#include "tess/planner/planner.hpp"
#include "tess/sim/renderer.hpp"

namespace {

double process_cpu() {
  timespec ts;
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return ts.tv_sec + 1e-9 * ts.tv_nsec;
}

double wall() {
  timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return ts.tv_sec + 1e-9 * ts.tv_nsec;
}

double quantile(std::vector<double> v, double q) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  return v[static_cast<std::size_t>(q * (v.size() - 1) + 0.5)];
}

}  // namespace

int main(int argc, char** argv) {
  using namespace tess;
  const int per_tuple = argc > 1 ? std::max(1, std::atoi(argv[1])) : 3;
  const std::vector<std::string> O = {"cross", "cube", "cylinder", "milk"};
  const std::vector<std::string> C = {"bin", "mug", "plate", "mug_nh"};
  const std::vector<std::string> B = {"red", "green", "blue", "yellow"};
  const sim::SceneSpec spec = sim::default_scene();
  sim::Renderer renderer(spec.camera.width, spec.camera.height);
  sim::EpisodeOptions options;
  options.render = true;
  const planner::PlannerSettings settings;

  std::map<sim::StageKind, std::vector<double>> ipopt_wall, ipopt_cpu;
  std::vector<double> steps;
  int demos = 0, attempts = 0;
  const double c0 = process_cpu(), w0 = wall();
  // The orthogonal 16 tuples: button = object XOR receptacle.
  for (int o = 0; o < 4; ++o)
    for (int c = 0; c < 4; ++c)
      for (int k = 0; k < per_tuple; ++k) {
        const sim::Task task = sim::pick_place_press(O[o], C[c], B[o ^ c]);
        const std::uint64_t seed = 1000003ull * (16 * k + 4 * o + c + 1);
        const planner::PlannedDemo d =
            planner::plan_demo(spec, task, seed, settings, options, &renderer);
        ++demos;
        attempts += d.attempts;
        steps.push_back(d.recording.outcome.steps);
        for (const planner::SolveStats& s : d.stats) {
          ipopt_wall[s.kind].push_back(1000 * s.seconds);
          ipopt_cpu[s.kind].push_back(1000 * s.cpu_seconds);
        }
      }
  const double cpu = process_cpu() - c0, elapsed = wall() - w0;
  const double rate = demos / cpu;
  std::printf("planner: %d pick_place_press demos (16 tuples x %d), both 84x84 cameras rendered\n",
              demos, per_tuple);
  std::printf("  demos per second per core    %.2f  (CPU %.1f s, wall %.1f s)\n", rate, cpu,
              elapsed);
  std::printf("  planner success rate         %.1f%%  (%d episodes for %d demos)\n",
              100.0 * demos / attempts, attempts, demos);
  std::printf("  median episode length        %.0f steps (p90 %.0f)\n", quantile(steps, 0.5),
              quantile(steps, 0.9));
  const char* names[] = {"pick", "place", "press"};
  for (auto& [kind, v] : ipopt_cpu)
    std::printf(
        "  Ipopt per %-5s stage         median %.1f ms, p90 %.1f ms CPU (wall median %.1f ms)\n",
        names[static_cast<int>(kind)], quantile(v, 0.5), quantile(v, 0.9),
        quantile(ipopt_wall[kind], 0.5));
  std::printf("  projected 320-demo dataset   %.0f s on 2 cores (aim: under 300 s)\n",
              320 / (2 * rate));
  return 0;
}
