// The file layout in one place: robomimic's keys and dtypes, tessera's extra attributes, and the
// mask split. Writer, validator and merge all follow this table.
#pragma once
#include <cstdint>
#include <string>
#include <variant>
#include <vector>

#include "hdf5_util.hpp"

namespace tess::data {

inline constexpr std::int64_t kFormatVersion = 1;
inline constexpr int kActionDim = 7;

// Attributes on `data` that DatasetInfo::attributes may not reuse.
inline const std::vector<std::string> kReservedDataAttributes = {"total", "env_args", "key",
                                                                 "attempts", "format_version"};

// How a per-step array's trailing dimensions are determined.
enum class Width {
  none,    // (T,)
  fixed,   // (T, width)
  state,   // (T, S), S shared by every demo of the file
  object,  // (T, D), D shared likewise
  image,   // (T, H, W, 3), H and W shared likewise
};

// The DemoRecord vector a field is read into and written from.
using Member = std::variant<std::vector<float> DemoRecord::*, std::vector<double> DemoRecord::*,
                            std::vector<std::uint8_t> DemoRecord::*>;

struct Field {
  const char* key;  // relative to data/demo_N
  Dtype dtype;
  Width width;
  int columns;  // for Width::fixed
  Member member;
};

// Every per-step array in the order it is written; "actions" comes first and sets T.
const std::vector<Field>& fields();

// The dataset-wide trailing dimensions every demo must share (the image size is 0 x 0 when the
// file has no cameras; then the image arrays are absent, as in robomimic's low_dim files).
struct Dims {
  int state = 0, object = 0, height = 0, width = 0;
  bool images() const { return height > 0; }
  bool operator==(const Dims&) const = default;
};

// The stored shape a field must have for a demo of T steps.
std::vector<hsize_t> expected_shape(const Field& f, hsize_t steps, const Dims& d);

// Calls fn(vector&) with the DemoRecord member that holds field f (const or not).
template <class Record, class Fn>
void with_field(Record& r, const Field& f, Fn&& fn) {
  std::visit([&](auto member) { fn(r.*member); }, f.member);
}

std::string demo_name(int index);  // "demo_7"
// The index of a "demo_<n>" name written in canonical decimal, or -1.
long parse_demo_name(const std::string& name);

// Splits demo indices 0..n-1 like robomimic's split_train_val: floor(valid_fraction * n) demos
// chosen by a seeded shuffle go to valid, the rest to train; both sorted.
struct Split {
  std::vector<int> train, valid;
};
Split split_demos(int n, double valid_fraction, std::uint64_t seed);

}  // namespace tess::data
