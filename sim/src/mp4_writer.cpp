// The one MP4 writer: OpenCV's VideoWriter on a temporary that keeps the path's extension,
// because OpenCV picks the container by it.
#include "tess/sim/mp4_writer.hpp"

#include <filesystem>
#include <opencv2/videoio.hpp>
#include <stdexcept>

#include "bgr.hpp"
#include "tess/base/atomic_file.hpp"

namespace tess::sim {

namespace {

std::string extension_or_mp4(const std::string& path) {
  const std::string ext = std::filesystem::path(path).extension().string();
  return ext.empty() ? ".mp4" : ext;
}

}  // namespace

struct Mp4Writer::Impl {
  Impl(const std::string& path) : file(path, extension_or_mp4(path)) {}
  base::TempFile file;
  cv::VideoWriter writer;
};

Mp4Writer::Mp4Writer(const std::string& path, int width, int height)
    : impl_(std::make_unique<Impl>(path)) {
  impl_->writer.open(impl_->file.temp(), cv::VideoWriter::fourcc('m', 'p', '4', 'v'), 20.0,
                     cv::Size(width, height));
  if (!impl_->writer.isOpened())
    throw std::runtime_error("cannot write video '" + path + "' (through '" + impl_->file.temp() +
                             "')");
}

// The writer is closed before the temporary file is removed (the members' order in Impl).
Mp4Writer::~Mp4Writer() = default;

void Mp4Writer::add(const Image& rgb) { impl_->writer.write(to_bgr(rgb)); }

void Mp4Writer::finish() {
  impl_->writer.release();
  if (impl_->file.commit())
    throw std::runtime_error("cannot rename '" + impl_->file.temp() + "' to '" +
                             impl_->file.path() + "'");
}

}  // namespace tess::sim
