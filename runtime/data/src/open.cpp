// Dataset validation on open: the file is HDF5, every key exists with its dtype and a shape
// consistent with the demo's actions and with demo_0, counts add up, masks name real demos.
#include <algorithm>
#include <filesystem>
#include <map>
#include <set>

#include "dataset_impl.hpp"

namespace tess::data {

namespace {

Handle open_group(hid_t parent, const std::string& name, const Where& w) {
  const std::string key = w.at(name);
  if (!has_link(parent, name, w)) fail(w.file, key, "missing");
  H5O_info_t info;
  check(H5Oget_info_by_name(parent, name.c_str(), &info, H5P_DEFAULT), w.file, key, "cannot read");
  if (info.type != H5O_TYPE_GROUP) fail(w.file, key, "expected a group");
  return Handle(H5Gopen2(parent, name.c_str(), H5P_DEFAULT), w.file, key, "cannot open");
}

void read_info(const std::string& path, DatasetInfo& info, long& total, hid_t data) {
  const Where w{path, "data"};
  std::int64_t version = read_int(data, "format_version", w);
  if (version != kFormatVersion)
    fail(w.file, w.key,
         "format_version " + std::to_string(version) + " is not supported (this build reads " +
             std::to_string(kFormatVersion) + ")");
  total = read_int(data, "total", w);
  info.env_args = read_string(data, "env_args", w);
  info.key = read_string(data, "key", w);
  info.attempts = static_cast<int>(read_int(data, "attempts", w));
  for (const std::string& name : attribute_names(data, w)) {
    const auto& reserved = kReservedDataAttributes;
    if (std::find(reserved.begin(), reserved.end(), name) == reserved.end())
      info.attributes[name] = read_string(data, name, w);
  }
}

}  // namespace

std::vector<std::string> demo_names(hid_t data, const Where& w) {
  std::vector<std::pair<long, std::string>> numbered;
  for (const std::string& name : child_names(data, w)) {
    long n = parse_demo_name(name);
    if (n < 0) fail(w.file, w.at(name), "unexpected member: robomimic expects only demo_N groups");
    numbered.emplace_back(n, name);
  }
  std::sort(numbered.begin(), numbered.end());
  std::vector<std::string> names;
  for (auto& [n, name] : numbered) names.push_back(name);
  return names;
}

namespace {

// Checks one per-step array; for demo_0 (`first`), fills in the file-wide dims it determines.
void check_field(hid_t group, const Field& f, hsize_t steps, Dims& dims, bool first,
                 const Where& w) {
  const std::string key = w.at(f.key);
  if (!has_link(group, f.key, w)) fail(w.file, key, "missing");
  ArrayShape s = array_shape(group, f.key, w);
  if (!type_is(s.type, f.dtype))
    fail(w.file, key,
         std::string("expected ") + dtype_name(f.dtype) + ", found " + describe_type(s.type));
  if (first) {
    if (f.width == Width::state && s.dims.size() == 2) dims.state = static_cast<int>(s.dims[1]);
    if (f.width == Width::object && s.dims.size() == 2) dims.object = static_cast<int>(s.dims[1]);
    // The first camera sets the image size; the second must match it.
    if (f.width == Width::image && !dims.images() && s.dims.size() == 4 && s.dims[1] > 0 &&
        s.dims[2] > 0) {
      dims.height = static_cast<int>(s.dims[1]);
      dims.width = static_cast<int>(s.dims[2]);
    }
  }
  std::vector<hsize_t> want = expected_shape(f, steps, dims);
  if (s.dims.size() != want.size())
    fail(w.file, key, "expected shape " + dims_text(want) + ", found " + dims_text(s.dims));
  if (s.dims[0] != steps)
    fail(w.file, key,
         "expected " + std::to_string(steps) + " rows like actions, found " +
             std::to_string(s.dims[0]));
  if (s.dims != want || (want.size() == 2 && want[1] == 0)) {
    const bool shared =
        f.width == Width::state || f.width == Width::object || f.width == Width::image;
    fail(w.file, key,
         "expected shape " + dims_text(want) + (shared && !first ? " like data/demo_0" : "") +
             ", found " + dims_text(s.dims));
  }
}

DemoMeta check_demo_group(hid_t data, const std::string& name, Dims& dims, bool first,
                          const Where& file_w) {
  const Where w{file_w.file, "data/" + name};
  Handle g = open_group(data, name, file_w);
  DemoMeta m;
  m.name = name;
  const Field& actions = fields().front();
  if (!has_link(g, actions.key, w)) fail(w.file, w.at(actions.key), "missing");
  ArrayShape a = array_shape(g, actions.key, w);
  if (a.dims.empty() || a.dims[0] == 0)
    fail(w.file, w.at(actions.key),
         "expected shape (T, 7) with T >= 1, found " + dims_text(a.dims));
  const hsize_t steps = a.dims[0];
  std::int64_t num_samples = read_int(g, "num_samples", w);
  if (num_samples != static_cast<std::int64_t>(steps))
    fail(w.file, w.key,
         "num_samples is " + std::to_string(num_samples) + " but actions has " +
             std::to_string(steps) + " rows");
  m.steps = static_cast<long>(steps);
  if (first) dims.height = dims.width = 0;
  const bool images = first ? has_link(g, "obs/agentview_image", w) : dims.images();
  for (const Field& f : fields()) {
    if (f.width == Width::image && !images) {
      if (has_link(g, f.key, w)) fail(w.file, w.at(f.key), "unexpected: data/demo_0 has no images");
      continue;
    }
    check_field(g, f, steps, dims, first, w);
  }
  m.task = read_string(g, "task", w);
  m.factors = read_strings(g, "factors", w);
  m.tuple = read_strings(g, "tuple", w);
  if (m.factors.size() != m.tuple.size())
    fail(w.file, w.key,
         std::to_string(m.factors.size()) + " factors but " + std::to_string(m.tuple.size()) +
             " levels in the tuple");
  m.seed = read_uint(g, "seed", w);
  std::int64_t attempts = read_int(g, "attempts", w);
  if (attempts < 1) fail(w.file, w.key, "attempts is " + std::to_string(attempts) + ", below 1");
  m.attempts = static_cast<int>(attempts);
  return m;
}

}  // namespace

std::vector<int> Dataset::Impl::read_mask(const std::string& name) const {
  const Where w{path, "mask"};
  const std::string key = w.at(name);
  Handle mask = open_group(file, "mask", Where{path, ""});
  if (!has_link(mask, name, w)) fail(path, key, "missing");
  std::map<std::string, int> index;
  for (size_t i = 0; i < demos.size(); ++i) index[demos[i].name] = static_cast<int>(i);
  std::vector<int> out;
  std::set<int> seen;
  for (const std::string& demo : read_byte_strings(mask, name, w)) {
    auto it = index.find(demo);
    if (it == index.end()) fail(path, key, "names '" + demo + "', which is not in data");
    if (!seen.insert(it->second).second) fail(path, key, "names " + demo + " twice");
    out.push_back(it->second);
  }
  return out;
}

void Dataset::Impl::open(const std::string& file_path) {
  path = file_path;
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) fail(path, "", "no such file");
  htri_t is_hdf5 = H5Fis_hdf5(path.c_str());
  if (is_hdf5 < 0) fail(path, "", "cannot read (" + hdf5_message() + ")");
  if (is_hdf5 == 0) fail(path, "", "not an HDF5 file (no HDF5 signature found)");
  file = open_read_only(path);

  const Where root{path, ""};
  Handle data = open_group(file, "data", root);
  read_info(path, info, total, data);
  long sum = 0, attempts = 0;
  for (const std::string& name : demo_names(data, Where{path, "data"})) {
    demos.push_back(check_demo_group(data, name, dims, demos.empty(), Where{path, "data"}));
    const DemoMeta& m = demos.back();
    if (m.factors != demos.front().factors)
      fail(path, "data/" + m.name, "factor names differ from data/demo_0's");
    sum += m.steps;
    attempts += m.attempts;
  }
  if (total != sum)
    fail(path, "data",
         "total is " + std::to_string(total) + " but the demos hold " + std::to_string(sum) +
             " samples");
  if (info.attempts < attempts)
    fail(path, "data",
         "attempts is " + std::to_string(info.attempts) + " but the demos record " +
             std::to_string(attempts));

  train = read_mask("train");
  valid = read_mask("valid");
  std::vector<int> owner(demos.size(), 0);
  for (int i : train) owner[i] |= 1;
  for (int i : valid) owner[i] |= 2;
  for (size_t i = 0; i < owner.size(); ++i) {
    if (owner[i] == 3) fail(path, "mask", demos[i].name + " is in both mask/train and mask/valid");
    if (owner[i] == 0)
      fail(path, "mask", demos[i].name + " is in neither mask/train nor mask/valid");
  }
}

}  // namespace tess::data
