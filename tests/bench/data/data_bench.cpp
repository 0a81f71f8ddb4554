// Write and read throughput, compression ratio and bytes per demo of robomimic-layout datasets
// of synthetic 150-step demos with two 84 x 84 cameras, for gzip levels 1, 4, 6 and image chunks
// of 1, 10 and 20 frames. Open (full validation) time is given separately from reading.
// usage: data_bench [demos]
#include <hdf5.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <string>

#include "synthetic.hpp"

using namespace tess::data;
using Clock = std::chrono::steady_clock;
constexpr int kRepeats = 3;

namespace {

double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

std::size_t raw_bytes(const DemoRecord& d) {
  return d.actions.size() * 4 + d.dones.size() * 8 +
         8 * (d.rewards.size() + d.states.size() + d.robot0_eef_pos.size() +
              d.robot0_eef_quat.size() + d.robot0_gripper_qpos.size() + d.object.size()) +
         d.agentview_image.size() + d.robot0_eye_in_hand_image.size();
}

// Bytes on disk of the two image arrays of demo_0, for the image-only compression ratio.
hsize_t image_storage(const std::string& path) {
  hid_t f = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  hsize_t bytes = 0;
  for (const char* key :
       {"data/demo_0/obs/agentview_image", "data/demo_0/obs/robot0_eye_in_hand_image"}) {
    hid_t d = H5Dopen2(f, key, H5P_DEFAULT);
    bytes += H5Dget_storage_size(d);
    H5Dclose(d);
  }
  H5Fclose(f);
  return bytes;
}

}  // namespace

int main(int argc, char** argv) {
  const int n = argc > 1 ? std::atoi(argv[1]) : 8;
  const testing::SyntheticShape shape{150, 84, 84, 45, 28};
  std::vector<DemoRecord> demos;
  std::size_t raw = 0;
  for (int i = 0; i < n; ++i) {
    demos.push_back(testing::synthetic_demo(i, testing::synthetic_tuple(i), shape));
    raw += raw_bytes(demos.back());
  }
  const double image_raw = static_cast<double>(demos[0].agentview_image.size() * 2);
  const std::string dir =
      (std::filesystem::temp_directory_path() / ("tess_data_bench_" + std::to_string(::getpid())))
          .string();
  std::filesystem::create_directories(dir);
  std::printf("%d demos x 150 steps, 2 cameras 84x84: %.1f MB raw (%.2f MB per demo)\n", n,
              raw / 1e6, raw / 1e6 / n);
  std::printf("best of %d runs; reads come from the page cache (the file was just written)\n",
              kRepeats);
  std::printf("%5s %6s | %9s %9s | %7s %7s %10s | %8s %9s %11s\n", "gzip", "chunk", "write MB/s",
              "disk MB/s", "ratio", "images", "bytes/demo", "open ms", "read MB/s",
              "no-img ms/demo");
  {  // warm-up: first-touch page faults and HDF5's initialisation are not part of any figure
    DatasetWriter w(dir + "/warm.hdf5", testing::synthetic_info());
    for (const auto& d : demos) w.add(d);
    w.finish();
  }
  for (int level : {1, 4, 6})
    for (int chunk : {1, 10, 20}) {
      WriteOptions o;
      o.gzip_level = level;
      o.image_chunk_frames = chunk;
      const std::string path = dir + "/bench.hdf5";
      // The best of a few runs: the machine is shared, and the minimum is the least disturbed.
      double write_s = 1e30, open_s = 1e30, read_s = 1e30, lowdim_s = 1e30;
      std::size_t check = 0;
      for (int rep = 0; rep < kRepeats; ++rep) {
        auto t0 = Clock::now();
        {
          DatasetWriter w(path, testing::synthetic_info(), o);
          for (const auto& d : demos) w.add(d);
          w.finish();
        }
        write_s = std::min(write_s, seconds_since(t0));
        t0 = Clock::now();
        Dataset ds = Dataset::open(path);
        open_s = std::min(open_s, seconds_since(t0));
        t0 = Clock::now();
        for (int i = 0; i < ds.size(); ++i) check += ds.read(i).agentview_image.size();
        read_s = std::min(read_s, seconds_since(t0));
        t0 = Clock::now();
        for (int i = 0; i < ds.size(); ++i) check += ds.read(i, false).actions.size();
        lowdim_s = std::min(lowdim_s, seconds_since(t0));
      }
      if (check == 0) return 1;
      const double disk = static_cast<double>(std::filesystem::file_size(path));
      std::printf("%5d %6d | %9.1f %9.1f | %6.1fx %6.1fx %10.0f | %8.2f %9.1f %11.2f\n", level,
                  chunk, raw / 1e6 / write_s, disk / 1e6 / write_s, raw / disk,
                  image_raw / static_cast<double>(image_storage(path)), disk / n, 1e3 * open_s,
                  raw / 1e6 / read_s, 1e3 * lowdim_s / n);
    }
  // Merge of 3 shards copies compressed chunks as they are.
  WriteOptions o;
  std::vector<std::string> shards;
  for (int s = 0; s < 3; ++s) {
    shards.push_back(dir + "/shard" + std::to_string(s) + ".hdf5");
    DatasetWriter w(shards.back(), testing::synthetic_info(), o);
    for (int i = s; i < n; i += 3) w.add(demos[i]);
    w.finish();
  }
  auto t0 = Clock::now();
  merge(shards, dir + "/merged.hdf5", testing::synthetic_info(), o);
  const double merge_s = seconds_since(t0);
  std::printf("merge of 3 shards (gzip 4, chunk 10): %.1f MB on disk in %.3f s (%.0f MB/s raw)\n",
              std::filesystem::file_size(dir + "/merged.hdf5") / 1e6, merge_s, raw / 1e6 / merge_s);
  std::filesystem::remove_all(dir);
}
