// robomimic-layout HDF5 datasets of demonstrations: writing (atomically), opening with full
// validation, reading demos back, merging worker shards.
// CONTRACT between the data module and the rest of the runtime: the helper implementing it may
// add members and functions but must not change what is declared here without telling the lead.
#pragma once
#include <cstdint>
#include <map>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

namespace tess::data {

// Any problem with a dataset file; the message names the file and the HDF5 key
// ("data.h5: data/demo_3/obs/object: expected (120, 68) float64, found (119, 68)").
struct DataError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// One demonstration in memory. Per-step arrays are row-major (T, ...) as stored.
struct DemoRecord {
  std::string task;                           // task name
  std::vector<std::string> factors;           // factor names of the tuple
  std::vector<std::string> tuple;             // level names, one per factor
  std::uint64_t seed = 0;                     // world + planner seed that produced it (replayable)
  int attempts = 1;                           // planner episodes spent on it, this one included
  int steps = 0;                              // T
  int image_height = 0, image_width = 0;      // 0 when the demo has no images
  std::vector<float> actions;                 // T x 7, in [-1, 1]
  std::vector<double> rewards;                // T (1 at the step the task succeeded, else 0)
  std::vector<std::uint8_t> dones;            // T (1 at the last step)
  std::vector<double> states;                 // T x state_dim
  std::vector<std::uint8_t> agentview_image;  // T x H x W x 3
  std::vector<std::uint8_t> robot0_eye_in_hand_image;  // T x H x W x 3
  std::vector<double> robot0_eef_pos;                  // T x 3
  std::vector<double> robot0_eef_quat;                 // T x 4 (x y z w)
  std::vector<double> robot0_gripper_qpos;             // T x 2
  std::vector<double> object;                          // T x object_dim
  int state_dim() const { return steps ? static_cast<int>(states.size()) / steps : 0; }
  int object_dim() const { return steps ? static_cast<int>(object.size()) / steps : 0; }
  // Appends step t's two camera frames to out, agentview then eye-in-hand: the order in which
  // the pose encoder takes them.
  void append_frames(int t, std::vector<std::uint8_t>& out) const {
    const std::ptrdiff_t frame = static_cast<std::ptrdiff_t>(image_height) * image_width * 3;
    for (const auto* cam : {&agentview_image, &robot0_eye_in_hand_image})
      out.insert(out.end(), cam->begin() + t * frame, cam->begin() + (t + 1) * frame);
  }
};

// File-level attributes on the `data` group besides robomimic's `total`.
struct DatasetInfo {
  std::string env_args;  // JSON: task, scene, camera settings (robomimic's env_args)
  std::string key;       // the cache key the file was made under
  std::map<std::string, std::string> attributes;  // more string attributes (planner settings...)
  int attempts = 0;  // planner episodes run in total; 0 when writing: the demos' own (merge: the
                     // shards' own), else at least that many
};

struct WriteOptions {
  int gzip_level = 4;
  int image_chunk_frames = 10;
  double valid_fraction = 0.1;  // mask/valid gets this share of demos (seeded), mask/train the rest
  std::uint64_t mask_seed = 0;
};

// Writes to "<path>.tmp-<pid>" and renames onto `path` in finish(); destroying the writer
// before finish() removes the temporary file. Demos are numbered demo_0, demo_1, ... in order.
// add() refuses (DataError, writer still usable) a demo with inconsistent sizes, NaN/Inf,
// actions outside [-1, 1], or dimensions / factor names unlike the first demo's; a demo with
// image_height == 0 has no image arrays (then no demo of the file may have them). finish()
// validates the file by opening it before the rename.
class DatasetWriter {
 public:
  DatasetWriter(std::string path, DatasetInfo info, WriteOptions options = {});
  ~DatasetWriter();
  void add(const DemoRecord& demo);  // throws DataError on inconsistent shapes
  void finish();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

struct TupleCount {
  std::vector<std::string> tuple;
  int demos = 0;
  long steps = 0;
};

// An opened, fully validated dataset (every key, dtype, shape and attribute checked on open).
class Dataset {
 public:
  static Dataset open(const std::string& path);  // throws DataError
  const std::string& path() const;
  const DatasetInfo& info() const;
  int size() const;  // demos
  long total_steps() const;
  std::vector<std::string> factors() const;
  std::vector<TupleCount> per_tuple() const;  // in first-appearance order
  double planner_success_rate() const;        // demos / attempts
  // images = false leaves both image vectors empty (image_height / width still say the size).
  DemoRecord read(int i, bool images = true) const;      // throws DataError
  std::vector<int> mask(const std::string& name) const;  // "train" / "valid": demo indices
  std::string summary() const;  // a few lines: demos per tuple, steps, planner success rate
  ~Dataset();
  Dataset(Dataset&&) noexcept;
  Dataset& operator=(Dataset&&) noexcept;

 private:
  Dataset();
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// Concatenates complete shard files (made by worker processes, each with its own writer) into
// one dataset at `path`, atomically, renumbering demos in shard order (HDF5 object copy, no
// recompression). Masks are recomputed from `options` over the merged demos, so merging shards
// gives the same file contents as one writer given the same demos in the same order (the
// shards' gzip level and chunking are kept; only the mask fields of `options` apply).
void merge(const std::vector<std::string>& shards, const std::string& path, DatasetInfo info,
           WriteOptions options = {});

// Removes "<path>.tmp-<pid>" files whose writer process no longer exists (a worker killed
// mid-write cannot clean up after itself); a live writer's temporary is kept. Returns how many
// were removed.
int remove_stale_temporaries(const std::string& path);

}  // namespace tess::data
