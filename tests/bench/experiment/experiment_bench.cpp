// Evaluation throughput on pick_place_press in the paper's scene: episodes (and control steps)
// per second for the oracle and for default-size random policies with 1 and 2 workers, and,
// in one process, the time spent in the agent (policy inference), in rendering and in the rest
// (physics, stage tracking, observation).
#include <sys/resource.h>

#include <time.h>

#include <algorithm>
#include <chrono>
#include <cstdio>

#include "agents.hpp"
#include "policies.hpp"
#include "tess/experiment/evaluate.hpp"
#include "tess/sim/renderer.hpp"

namespace tess::experiment {
namespace {

using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point t) {
  return std::chrono::duration<double>(Clock::now() - t).count();
}

// CPU seconds of this process so far: the time split below counts work done, not the waiting
// for a core that other processes hold.
double process_cpu() {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

// Forwards to an agent, adding the CPU time of its act calls (in this process; workers keep
// their own copy).
class TimedAgent final : public Agent {
 public:
  TimedAgent(std::unique_ptr<Agent> inner, double& seconds)
      : inner_(std::move(inner)), seconds_(seconds) {}
  bool needs_images() const override { return inner_->needs_images(); }
  void reset(int slot, const std::vector<int>& instruction, std::uint64_t seed) override {
    inner_->reset(slot, instruction, seed);
  }
  std::vector<sim::Action> act(const std::vector<int>& slots,
                               const std::vector<const sim::Observation*>& obs) override {
    const double t = process_cpu();
    std::vector<sim::Action> a = inner_->act(slots, obs);
    seconds_ += process_cpu() - t;
    return a;
  }

 private:
  std::unique_ptr<Agent> inner_;
  double& seconds_;
};

// CPU seconds of this process and of its reaped children (the workers).
double cpu_seconds() {
  double s = 0;
  for (int who : {RUSAGE_SELF, RUSAGE_CHILDREN}) {
    rusage u{};
    getrusage(who, &u);
    s += static_cast<double>(u.ru_utime.tv_sec + u.ru_stime.tv_sec) +
         1e-6 * static_cast<double>(u.ru_utime.tv_usec + u.ru_stime.tv_usec);
  }
  return s;
}

struct Run {
  double wall = 0, agent = 0, cpu = 0;
  long episodes = 0, steps = 0;
  double success = 0;
};

Run run(const std::function<std::unique_ptr<Agent>()>& make, const EvalSpec& spec) {
  Run r;
  const double cpu = cpu_seconds();
  const auto t = Clock::now();
  const EvalResult res =
      evaluate([&] { return std::make_unique<TimedAgent>(make(), r.agent); }, spec);
  r.wall = seconds_since(t);
  r.cpu = cpu_seconds() - cpu;
  r.episodes = static_cast<long>(res.episodes.size());
  for (const Episode& e : res.episodes) r.steps += e.outcome.steps;
  r.success = res.total;
  return r;
}

void print_rate(const char* agent, int jobs, const Run& r) {
  std::printf("%-22s %4d %8.2f %10.0f %8.1f %12.1f %7.0f%%\n", agent, jobs, r.episodes / r.wall,
              r.steps / r.wall, r.wall, 1e3 * r.cpu / static_cast<double>(r.episodes), r.success);
}

// CPU time (jobs 1: all of it in this process) split into agent, rendering and the rest.
void print_split(const char* agent, const Run& r, double render) {
  const double per_step = 1e3 / static_cast<double>(r.steps);
  const double rest = r.cpu - r.agent - render;
  std::printf("%-22s %9.3f %9.3f %9.3f %9.3f   %3.0f%% / %3.0f%% / %3.0f%%\n", agent,
              r.cpu * per_step, r.agent * per_step, render * per_step, rest * per_step,
              100 * r.agent / r.cpu, 100 * render / r.cpu, 100 * rest / r.cpu);
}

int main_() {
  const test::Space space{{"cross", "cube", "cylinder", "milk"},
                          {"bin", "mug", "plate", "mug_nh"},
                          {"red", "green", "blue", "yellow"}};
  EvalSpec spec;
  spec.scene = sim::default_scene();
  for (const EvalTuple& t : space.tuples())
    if (t.instruction[0] == t.instruction[2] || t.instruction[1] == t.instruction[2])
      spec.tuples.push_back(t);
  spec.tuples.resize(8);
  spec.trials = 4;
  spec.horizon = 200;
  spec.seed = 1;
  spec.progress = false;
  const auto oracle = [&] {
    return std::make_unique<test::OracleAgent>(
        spec.scene, [&](const std::vector<int>& l, std::uint64_t) { return space.task(l); });
  };
  const nn::Policy state = test::random_state_policy(12, {4, 4, 4}, false, 1);
  nn::EncoderConfig enc;
  const nn::Policy rgb = [&] {
    nn::Policy p = test::random_policy(nn::rgb_config(nn::FrozenEncoder(enc), {4, 4, 4}), false, 2);
    p.encoder = enc;
    return p;
  }();
  const auto state_agent = [&] { return policy_agent(state, 8); };
  const auto rgb_agent = [&] { return policy_agent(rgb, 8); };

  std::printf(
      "# pick_place_press, paper scene (4 objects, 4 receptacles, 4 buttons), %zu tuples x %d "
      "trials, "
      "horizon %d, lockstep batch %d; random policies run to the horizon\n",
      spec.tuples.size(), spec.trials, spec.horizon, spec.batch);
  std::printf(
      "# policies: default size (width 128, 2 Q-Former + 4 head layers, chunk 16, 10 Euler steps, "
      "execute 8), random weights\n");
  std::printf("%-22s %4s %8s %10s %8s %12s %8s\n", "agent", "jobs", "ep/s", "steps/s", "wall s",
              "cpu ms/ep", "success");
  Run split[3];
  for (int jobs : {1, 2}) {
    spec.jobs = jobs;
    const Run o = run(oracle, spec), s = run(state_agent, spec), g = run(rgb_agent, spec);
    print_rate("oracle", jobs, o);
    print_rate("state policy", jobs, s);
    print_rate("rgb policy", jobs, g);
    if (jobs == 1) {
      split[0] = o;
      split[1] = s;
      split[2] = g;
    }
  }
  // Rendering, measured directly: observing with both 84 x 84 cameras minus observing without.
  const double render_per_step = [&] {
    sim::World w(spec.scene, 3);
    sim::Renderer renderer(std::max(spec.scene.camera.width, spec.scene.video.width),
                           std::max(spec.scene.camera.height, spec.scene.video.height));
    const int n = 300;
    for (int i = 0; i < 20; ++i) sim::observe(w, &renderer);  // llvmpipe compiles its shaders first
    double t = process_cpu();
    for (int i = 0; i < n; ++i) sim::observe(w, &renderer);
    const double with = process_cpu() - t;
    t = process_cpu();
    for (int i = 0; i < n; ++i) sim::observe(w, nullptr);
    return (with - (process_cpu() - t)) / n;
  }();
  std::printf(
      "\n# where the time goes, one process (jobs 1), CPU ms per control step (one step of one "
      "episode)\n");
  std::printf("%-22s %9s %9s %9s %9s   %s\n", "agent", "total", "agent", "render", "sim+rest",
              "agent / render / sim+rest");
  print_split("oracle", split[0], 0);
  print_split("state policy", split[1], 0);
  print_split("rgb policy", split[2], render_per_step * static_cast<double>(split[2].steps));
  std::printf(
      "# render = both 84 x 84 cameras, %.3f ms per step (sim::observe with and without a "
      "renderer); "
      "agent = policy inference, with the frozen encoder for rgb\n",
      render_per_step * 1e3);
  return 0;
}

}  // namespace
}  // namespace tess::experiment

int main() { return tess::experiment::main_(); }
