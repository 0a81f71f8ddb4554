// The episode loop: observe, act, step, judge; videos and images written whole, renamed into place.
#include "tess/sim/episode.hpp"

#include <filesystem>
#include <memory>
#include <opencv2/imgcodecs.hpp>
#include <stdexcept>

#include "bgr.hpp"
#include "tess/base/atomic_file.hpp"
#include "tess/sim/mp4_writer.hpp"

namespace tess::sim {

Outcome run_episode(World& world, const Task& task, const Controller& controller,
                    const EpisodeOptions& options, Renderer* renderer) {
  if (options.horizon < 1)
    throw std::invalid_argument("horizon must be at least 1, got " +
                                std::to_string(options.horizon));
  if ((options.render || !options.video_path.empty()) && !renderer)
    throw std::invalid_argument("run_episode: rendering or a video needs a renderer");
  StageTracker tracker(world.spec(), task);
  const CameraSpec& vs = world.spec().video;
  std::unique_ptr<Mp4Writer> video;
  if (!options.video_path.empty())
    video = std::make_unique<Mp4Writer>(options.video_path, vs.width, vs.height);
  int steps = 0;
  while (steps < options.horizon) {
    if (video) video->add(renderer->render(world, CameraId::agentview, vs.width, vs.height));
    const Observation obs = observe(world, options.render ? renderer : nullptr);
    world.step(controller(obs));
    ++steps;
    tracker.update(world, steps);
    if (options.stop_on_success && tracker.done()) break;
  }
  if (video) {
    video->add(renderer->render(world, CameraId::agentview, vs.width, vs.height));
    video->finish();
  }
  return tracker.outcome(steps);
}

void write_image(const Image& image, const std::string& path) {
  // The temporary keeps the extension, which OpenCV picks the format by.
  base::TempFile tmp(path, std::filesystem::path(path).extension().string());
  bool ok = false;
  try {
    ok = cv::imwrite(tmp.temp(), to_bgr(image));
  } catch (const cv::Exception& e) {
    throw std::runtime_error("cannot write image '" + path + "': " + e.what());
  }
  if (!ok) throw std::runtime_error("cannot write image '" + path + "'");
  if (tmp.commit())
    throw std::runtime_error("cannot rename '" + tmp.temp() + "' to '" + path + "'");
}

void save_png(const World& world, Renderer& renderer, const std::string& path) {
  const CameraSpec& vs = world.spec().video;
  const Image a = renderer.render(world, CameraId::agentview, vs.width, vs.height);
  const Image b = renderer.render(world, CameraId::eye_in_hand, vs.width, vs.height);
  Image both;
  both.height = vs.height;
  both.width = 2 * vs.width;
  both.data.resize(static_cast<std::size_t>(both.height) * both.width * 3);
  const std::size_t row = static_cast<std::size_t>(vs.width) * 3;
  for (int r = 0; r < vs.height; ++r) {
    std::copy_n(&a.data[r * row], row, &both.data[2 * r * row]);
    std::copy_n(&b.data[r * row], row, &both.data[(2 * r + 1) * row]);
  }
  write_image(both, path);
}

}  // namespace tess::sim
