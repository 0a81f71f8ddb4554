// The temporary's name, its removal on failure, and whole-file writes through a stream.
#include "tess/base/atomic_file.hpp"

#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <utility>

namespace tess::base {

std::string temp_path_for(const std::string& path, long pid, const std::string& suffix) {
  return path + ".tmp-" + std::to_string(pid) + suffix;
}

TempFile::TempFile(std::string path, const std::string& suffix)
    : path_(std::move(path)), temp_(temp_path_for(path_, ::getpid(), suffix)) {}

TempFile::~TempFile() {
  if (!committed_) std::remove(temp_.c_str());
}

std::error_code TempFile::commit() {
  std::error_code ec;
  std::filesystem::rename(temp_, path_, ec);
  if (ec) {
    std::remove(temp_.c_str());
  }
  committed_ = true;  // renamed, or removed just now
  return ec;
}

AtomicWriteError::AtomicWriteError(Step s, std::string t, std::string r)
    : std::runtime_error("cannot write through '" + t + "': " + r),
      step(s),
      temp(std::move(t)),
      reason(std::move(r)) {}

void write_file_atomic(const std::string& path, const std::function<void(std::ostream&)>& write) {
  TempFile file(path);
  {
    std::ofstream out(file.temp(), std::ios::binary | std::ios::trunc);
    if (!out)
      throw AtomicWriteError(AtomicWriteError::Step::create, file.temp(), std::strerror(errno));
    write(out);
    out.close();
    if (!out) throw AtomicWriteError(AtomicWriteError::Step::write, file.temp(), "write failed");
  }
  if (const std::error_code ec = file.commit())
    throw AtomicWriteError(AtomicWriteError::Step::rename, file.temp(), ec.message());
}

void write_file_atomic(const std::string& path, std::string_view bytes) {
  write_file_atomic(path, [&](std::ostream& out) {
    out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  });
}

}  // namespace tess::base
