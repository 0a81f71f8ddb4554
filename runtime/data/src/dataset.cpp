// Dataset: an opened, validated file; reads demos back and summarises them.
#include <algorithm>
#include <cstdio>
#include <set>
#include <sstream>

#include "dataset_impl.hpp"

namespace tess::data {

namespace {

std::string tuple_text(const std::vector<std::string>& t) {
  std::string s = "(";
  for (size_t i = 0; i < t.size(); ++i) s += (i ? ", " : "") + t[i];
  return s + ")";
}

}  // namespace

Dataset::Dataset() : impl_(std::make_unique<Impl>()) {}
Dataset::~Dataset() {
  if (!impl_) return;
  Hdf5Lock lock;
  impl_.reset();
}
Dataset::Dataset(Dataset&&) noexcept = default;
Dataset& Dataset::operator=(Dataset&& o) noexcept {
  if (this != &o) {
    Hdf5Lock lock;
    impl_ = std::move(o.impl_);
  }
  return *this;
}

Dataset Dataset::open(const std::string& path) {
  Hdf5Lock lock;
  Dataset d;
  d.impl_->open(path);
  return d;
}

const std::string& Dataset::path() const { return impl_->path; }
const DatasetInfo& Dataset::info() const { return impl_->info; }
int Dataset::size() const { return static_cast<int>(impl_->demos.size()); }
long Dataset::total_steps() const { return impl_->total; }

std::vector<std::string> Dataset::factors() const {
  return impl_->demos.empty() ? std::vector<std::string>{} : impl_->demos.front().factors;
}

std::vector<TupleCount> Dataset::per_tuple() const {
  std::vector<TupleCount> out;
  for (const DemoMeta& m : impl_->demos) {
    auto it = std::find_if(out.begin(), out.end(),
                           [&](const TupleCount& c) { return c.tuple == m.tuple; });
    if (it == out.end()) it = out.insert(out.end(), TupleCount{m.tuple, 0, 0});
    it->demos += 1;
    it->steps += m.steps;
  }
  return out;
}

double Dataset::planner_success_rate() const {
  return impl_->info.attempts > 0 ? static_cast<double>(size()) / impl_->info.attempts : 0.0;
}

DemoRecord Dataset::read(int i, bool images) const {
  Hdf5Lock lock;
  const Impl& d = *impl_;
  if (i < 0 || i >= size())
    fail(d.path, "",
         "demo index " + std::to_string(i) + " is out of range (" + std::to_string(size()) +
             " demos)");
  const DemoMeta& m = d.demos[i];
  const Where w{d.path, "data/" + m.name};
  Handle group(H5Gopen2(d.file, w.key.c_str(), H5P_DEFAULT), w.file, w.key, "cannot open");
  DemoRecord r;
  r.task = m.task;
  r.factors = m.factors;
  r.tuple = m.tuple;
  r.seed = m.seed;
  r.attempts = m.attempts;
  r.steps = static_cast<int>(m.steps);
  r.image_height = d.dims.height;
  r.image_width = d.dims.width;
  for (const Field& f : fields()) {
    if (f.width == Width::image && !(images && d.dims.images())) continue;
    size_t count = 1;
    for (hsize_t n : expected_shape(f, m.steps, d.dims)) count *= n;
    with_field(r, f, [&](auto& v) {
      v.resize(count);
      if (f.dtype != Dtype::int64) {
        read_array(group, f.key, f.dtype, v.data(), w);
        return;
      }
      std::vector<std::int64_t> wide(count);
      read_array(group, f.key, f.dtype, wide.data(), w);
      for (size_t t = 0; t < count; ++t) {
        if (wide[t] != 0 && wide[t] != 1)
          fail(w.file, w.at(f.key),
               "value [" + std::to_string(t) + "] is " + std::to_string(wide[t]) + ", not 0 or 1");
        v[t] = static_cast<std::uint8_t>(wide[t]);
      }
    });
  }
  return r;
}

std::vector<int> Dataset::mask(const std::string& name) const {
  if (name == "train") return impl_->train;
  if (name == "valid") return impl_->valid;
  Hdf5Lock lock;
  return impl_->read_mask(name);
}

std::string Dataset::summary() const {
  const Impl& d = *impl_;
  std::set<std::string> tasks;
  for (const DemoMeta& m : d.demos) tasks.insert(m.task);
  std::ostringstream s;
  s << d.path << ": " << size() << " demos, " << d.total << " steps";
  if (size() > 0) {
    char mean[32];
    std::snprintf(mean, sizeof mean, "%.1f", static_cast<double>(d.total) / size());
    s << " (" << mean << " per demo)";
  }
  s << ", "
    << (d.dims.images()
            ? "2 cameras " + std::to_string(d.dims.height) + "x" + std::to_string(d.dims.width)
            : std::string("no cameras"));
  s << "\ntask" << (tasks.size() == 1 ? " " : "s ");
  bool first = true;
  for (const auto& t : tasks) s << (first ? "" : ", ") << t, first = false;
  s << "; masks: " << d.train.size() << " train, " << d.valid.size() << " valid\n";
  char rate[32];
  std::snprintf(rate, sizeof rate, "%.1f%%", 100.0 * planner_success_rate());
  s << "planner success rate " << rate << " (" << size() << " demos from " << d.info.attempts
    << " episodes)\n";
  s << "demos per tuple " << tuple_text(factors()) << ":";
  for (const TupleCount& c : per_tuple())
    s << "\n  " << tuple_text(c.tuple) << ": " << c.demos << (c.demos == 1 ? " demo, " : " demos, ")
      << c.steps << " steps";
  return s.str();
}

}  // namespace tess::data
