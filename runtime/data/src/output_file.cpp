// Atomic creation of a dataset file: temporary name, file-level attributes and masks, fsync,
// full validation, rename.
#include "output_file.hpp"

#include <fcntl.h>
#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <filesystem>

#include "layout.hpp"

namespace tess::data {

namespace {

void check_options(const std::string& path, const DatasetInfo& info, const WriteOptions& o) {
  if (o.gzip_level < 0 || o.gzip_level > 9)
    fail(path, "", "gzip_level must be 0..9, got " + std::to_string(o.gzip_level));
  if (o.image_chunk_frames < 1)
    fail(path, "",
         "image_chunk_frames must be at least 1, got " + std::to_string(o.image_chunk_frames));
  if (!(o.valid_fraction >= 0 && o.valid_fraction < 1))
    fail(path, "", "valid_fraction must be in [0, 1), got " + std::to_string(o.valid_fraction));
  if (info.attempts < 0) fail(path, "data", "attempts must not be negative");
  for (const auto& [name, value] : info.attributes) {
    const auto& reserved = kReservedDataAttributes;
    if (name.empty() || std::find(reserved.begin(), reserved.end(), name) != reserved.end())
      fail(path, "data", "attribute name '" + name + "' is reserved or empty");
  }
}

void write_mask(hid_t mask, const std::string& name, const std::vector<int>& demos,
                const Where& w) {
  std::vector<std::string> names;
  for (int i : demos) names.push_back(demo_name(i));
  write_byte_strings(mask, name, names, w);
}

// Data reaches the disk before the rename makes it visible under the final name.
void sync_file(const std::string& path) {
  int fd = ::open(path.c_str(), O_RDONLY);
  if (fd < 0) fail(path, "", "cannot reopen to sync");
  ::fsync(fd);
  ::close(fd);
}

}  // namespace

int remove_stale_temporaries(const std::string& path) {
  namespace fs = std::filesystem;
  const fs::path target(path);
  const fs::path dir = target.has_parent_path() ? target.parent_path() : fs::path(".");
  const std::string prefix = target.filename().string() + ".tmp-";  // base::temp_path_for's names
  std::error_code ec;
  int removed = 0;
  for (const auto& entry : fs::directory_iterator(dir, ec)) {
    const std::string name = entry.path().filename().string();
    if (name.size() <= prefix.size() || name.compare(0, prefix.size(), prefix) != 0) continue;
    const std::string digits = name.substr(prefix.size());
    if (digits.find_first_not_of("0123456789") != std::string::npos || digits.size() > 9) continue;
    const pid_t pid = static_cast<pid_t>(std::stol(digits));
    const bool alive = ::kill(pid, 0) == 0 || errno == EPERM;
    if (!alive && fs::remove(entry.path(), ec)) ++removed;
  }
  return removed;
}

OutputFile::OutputFile(std::string path, DatasetInfo info, WriteOptions options)
    : path_(std::move(path)), temp_(path_), info_(std::move(info)), options_(options) {
  Hdf5Lock lock;
  check_options(path_, info_, options_);
  // The 1.8 format keeps files readable by HDF5 1.8 and later and checksums the metadata, so
  // damaged headers are detected rather than misread.
  Handle fapl(H5Pcreate(H5P_FILE_ACCESS));
  H5Pset_libver_bounds(fapl, H5F_LIBVER_V110, H5F_LIBVER_V110);
  H5Pset_fclose_degree(fapl, H5F_CLOSE_STRONG);
  file_ = Handle(H5Fcreate(temp_.temp().c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, fapl), temp_.temp(),
                 "", "cannot create the file");
  data_ = Handle(H5Gcreate2(file_, "data", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), temp_.temp(),
                 "data", "cannot create");
}

OutputFile::~OutputFile() {
  if (committed_) return;
  Hdf5Lock lock;
  data_.reset();
  if (file_.valid()) H5Fclose(file_.get());
  file_ = Handle();
  H5Eclear2(H5E_DEFAULT);
  // temp_'s destructor removes the closed file.
}

void OutputFile::commit(int demos, long total, long demo_attempts) {
  Hdf5Lock lock;
  const Where w{temp_.temp(), "data"};
  long attempts = info_.attempts == 0 ? demo_attempts : info_.attempts;
  if (attempts < demo_attempts)
    fail(path_, "data",
         "attempts is " + std::to_string(attempts) + " but the demos record " +
             std::to_string(demo_attempts) + " planner episodes");
  write_int(data_, "total", total, w);
  write_string(data_, "env_args", info_.env_args.empty() ? "{}" : info_.env_args, w);
  write_string(data_, "key", info_.key, w);
  write_int(data_, "attempts", attempts, w);
  write_int(data_, "format_version", kFormatVersion, w);
  for (const auto& [name, value] : info_.attributes) write_string(data_, name, value, w);

  const Where mw{temp_.temp(), "mask"};
  Handle mask(H5Gcreate2(file_, "mask", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), temp_.temp(),
              "mask", "cannot create");
  Split split = split_demos(demos, options_.valid_fraction, options_.mask_seed);
  write_mask(mask, "train", split.train, mw);
  write_mask(mask, "valid", split.valid, mw);
  mask.reset();
  data_.reset();
  check(H5Fclose(file_.get()), temp_.temp(), "", "cannot close the file");
  file_ = Handle();
  sync_file(temp_.temp());
  Dataset::open(temp_.temp());  // a file at the final path is always one that opens
  if (temp_.commit()) fail(path_, "", "cannot rename " + temp_.temp() + " onto it");
  committed_ = true;
}

}  // namespace tess::data
