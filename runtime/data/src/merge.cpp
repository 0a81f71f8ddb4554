// merge: concatenates validated shard files into one dataset by HDF5 object copy, so the
// compressed image chunks are copied as they are, never decompressed or recompressed.
#include "dataset_impl.hpp"
#include "output_file.hpp"

namespace tess::data {

namespace {

// The trailing dimensions of a validated dataset, from its first demo without its images.
Dims dims_of(const Dataset& d) {
  DemoRecord r = d.read(0, false);
  return Dims{r.state_dim(), r.object_dim(), r.image_height, r.image_width};
}

}  // namespace

void merge(const std::vector<std::string>& shards, const std::string& path, DatasetInfo info,
           WriteOptions options) {
  Hdf5Lock lock;
  OutputFile out(path, std::move(info), options);
  Handle ocpypl(H5Pcreate(H5P_OBJECT_COPY));
  int count = 0;
  long total = 0, attempts = 0;
  Dims first_dims;
  std::vector<std::string> first_factors;
  std::string first_shard;
  for (const std::string& shard : shards) {
    Dataset d = Dataset::open(shard);
    if (d.size() == 0) {
      attempts += d.info().attempts;
      continue;
    }
    const Dims dims = dims_of(d);
    if (first_shard.empty()) {
      first_shard = shard;
      first_dims = dims;
      first_factors = d.factors();
    } else if (!(dims == first_dims) || d.factors() != first_factors) {
      fail(shard, "data", "demo dimensions or factor names differ from those in " + first_shard);
    }
    Handle file = open_read_only(shard);
    Handle data(H5Gopen2(file, "data", H5P_DEFAULT), shard, "data", "cannot open");
    for (const std::string& name : demo_names(data, Where{shard, "data"})) {
      const std::string target = demo_name(count);
      check(H5Ocopy(data, name.c_str(), out.data(), target.c_str(), ocpypl, H5P_DEFAULT), shard,
            "data/" + name, "cannot copy into " + out.temp_path() + " as data/" + target);
      ++count;
    }
    total += d.total_steps();
    attempts += d.info().attempts;
  }
  out.commit(count, total, attempts);
}

}  // namespace tess::data
