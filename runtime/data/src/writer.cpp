// DatasetWriter: streams demos into robomimic's layout, one group per demo, images gzip-chunked.
#include <algorithm>

#include "demo_check.hpp"
#include "layout.hpp"
#include "output_file.hpp"

namespace tess::data {

struct DatasetWriter::Impl {
  OutputFile out;
  int count = 0;
  long total = 0, attempts = 0;
  Dims dims;
  std::vector<std::string> factors;
  bool broken = false, finished = false;
  Impl(std::string path, DatasetInfo info, WriteOptions options)
      : out(std::move(path), std::move(info), options) {}
};

namespace {

// Writes `d` as the group data/<name>; `w` names it for messages.
void write_demo(hid_t data, const std::string& name, const DemoRecord& d, const Dims& dims,
                const WriteOptions& o, const Where& w) {
  Handle group(H5Gcreate2(data, name.c_str(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), w.file, w.key,
               "cannot create");
  const hsize_t T = d.steps;
  for (const Field& f : fields()) {
    if (f.width == Width::image && !dims.images()) continue;
    std::vector<hsize_t> shape = expected_shape(f, T, dims);
    std::vector<hsize_t> chunk = shape;
    int level = 0;
    if (f.width == Width::image) {
      chunk[0] = std::min<hsize_t>(T, o.image_chunk_frames);
      level = o.gzip_level;
    }
    with_field(d, f, [&](const auto& v) {
      if (f.dtype == Dtype::int64) {
        std::vector<std::int64_t> wide(v.begin(), v.end());
        write_array(group, f.key, f.dtype, shape, wide.data(), chunk, level, w);
      } else {
        write_array(group, f.key, f.dtype, shape, v.data(), chunk, level, w);
      }
    });
  }
  write_int(group, "num_samples", d.steps, w);
  write_string(group, "task", d.task, w);
  write_strings(group, "factors", d.factors, w);
  write_strings(group, "tuple", d.tuple, w);
  write_uint(group, "seed", d.seed, w);
  write_int(group, "attempts", d.attempts, w);
}

std::string dims_mismatch(const Dims& a, const Dims& first) {
  auto text = [](const Dims& d) {
    return "state " + std::to_string(d.state) + ", object " + std::to_string(d.object) +
           ", images " + std::to_string(d.height) + " x " + std::to_string(d.width);
  };
  return "dimensions (" + text(a) + ") differ from demo_0's (" + text(first) + ")";
}

}  // namespace

DatasetWriter::DatasetWriter(std::string path, DatasetInfo info, WriteOptions options)
    : impl_(std::make_unique<Impl>(std::move(path), std::move(info), options)) {}

DatasetWriter::~DatasetWriter() = default;

void DatasetWriter::add(const DemoRecord& demo) {
  Hdf5Lock lock;
  Impl& m = *impl_;
  const Where w{m.out.path(), "data/" + demo_name(m.count)};
  if (m.finished) fail(w.file, "", "add() after finish()");
  if (m.broken) fail(w.file, "", "add() after a failed write");
  Dims dims = check_demo(demo, w);
  if (m.count == 0) {
    m.dims = dims;
    m.factors = demo.factors;
  } else if (!(dims == m.dims)) {
    fail(w.file, w.key, dims_mismatch(dims, m.dims));
  } else if (demo.factors != m.factors) {
    fail(w.file, w.key, "factor names differ from demo_0's");
  }
  m.broken = true;  // until the demo is completely written
  write_demo(m.out.data(), demo_name(m.count), demo, m.dims, m.out.options(),
             Where{m.out.temp_path(), w.key});
  m.broken = false;
  ++m.count;
  m.total += demo.steps;
  m.attempts += demo.attempts;
}

void DatasetWriter::finish() {
  Hdf5Lock lock;
  Impl& m = *impl_;
  if (m.finished) return;
  if (m.broken) fail(m.out.path(), "", "finish() after a failed write");
  m.broken = true;  // a failed commit leaves the temporary half-written
  m.out.commit(m.count, m.total, m.attempts);
  m.broken = false;
  m.finished = true;
}

}  // namespace tess::data
