// The MP4 writer: a finished video reads back with its frames; an unfinished or unopenable one
// leaves nothing behind.
#include "tess/sim/mp4_writer.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <opencv2/videoio.hpp>
#include <stdexcept>

namespace tess::sim {
namespace {

namespace fs = std::filesystem;

class Mp4WriterTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("tess_mp4_" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  int files() const {
    return static_cast<int>(std::distance(fs::directory_iterator(dir_), fs::directory_iterator()));
  }

  static Image frame(int w, int h, std::uint8_t shade) {
    Image img;
    img.width = w;
    img.height = h;
    img.data.assign(static_cast<std::size_t>(w) * h * 3, shade);
    return img;
  }

  fs::path dir_;
};

TEST_F(Mp4WriterTest, AFinishedVideoHasItsFrames) {
  const std::string path = (dir_ / "v.mp4").string();
  Mp4Writer video(path, 32, 16);
  for (int t = 0; t < 5; ++t) video.add(frame(32, 16, static_cast<std::uint8_t>(40 * t)));
  video.finish();
  EXPECT_EQ(files(), 1);
  cv::VideoCapture in(path);
  ASSERT_TRUE(in.isOpened());
  EXPECT_EQ(in.get(cv::CAP_PROP_FRAME_WIDTH), 32);
  EXPECT_EQ(in.get(cv::CAP_PROP_FRAME_HEIGHT), 16);
  EXPECT_EQ(in.get(cv::CAP_PROP_FRAME_COUNT), 5);
}

TEST_F(Mp4WriterTest, AnUnfinishedVideoLeavesNothing) {
  {
    Mp4Writer video((dir_ / "v.mp4").string(), 32, 16);
    video.add(frame(32, 16, 100));
  }
  EXPECT_EQ(files(), 0);
}

TEST_F(Mp4WriterTest, AnUnopenableVideoThrowsAndLeavesNothing) {
  EXPECT_THROW(Mp4Writer((dir_ / "missing" / "v.mp4").string(), 32, 16), std::runtime_error);
  EXPECT_EQ(files(), 0);
}

}  // namespace
}  // namespace tess::sim
