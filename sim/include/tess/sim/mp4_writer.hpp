// An MP4 video of RGB frames (mp4v, 20 frames a second), written to a temporary beside its path
// and renamed onto it by finish(); a writer destroyed unfinished removes the temporary.
#pragma once
#include <memory>
#include <string>

#include "tess/sim/observation.hpp"

namespace tess::sim {

class Mp4Writer {
 public:
  // Frames of width x height; throws std::runtime_error when the video cannot be opened.
  Mp4Writer(const std::string& path, int width, int height);
  ~Mp4Writer();
  Mp4Writer(const Mp4Writer&) = delete;
  Mp4Writer& operator=(const Mp4Writer&) = delete;

  // One frame, RGB, of the writer's size.
  void add(const Image& rgb);
  // Closes the video and renames it onto the path; throws std::runtime_error when that fails.
  void finish();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace tess::sim
