// Files written whole or not at all: the bytes go to a temporary beside the path, which is then
// renamed onto it, and every failure removes the temporary. A reader never sees half a file.
#pragma once
#include <functional>
#include <ostream>
#include <stdexcept>
#include <string>
#include <string_view>
#include <system_error>

namespace tess::base {

// "<path>.tmp-<pid><suffix>": where process `pid` writes the file that becomes `path`. The pid
// keeps two processes writing one path apart; `suffix` keeps an extension a library reads (a
// video writer picks its container by it).
std::string temp_path_for(const std::string& path, long pid, const std::string& suffix = "");

// A temporary beside `path` for this process, for writers that fill it themselves (HDF5, video,
// a copy); commit() renames it onto `path`. Destroyed uncommitted, it removes the temporary.
class TempFile {
 public:
  explicit TempFile(std::string path, const std::string& suffix = "");
  ~TempFile();
  TempFile(const TempFile&) = delete;
  TempFile& operator=(const TempFile&) = delete;

  const std::string& path() const { return path_; }
  const std::string& temp() const { return temp_; }

  // Renames the temporary onto the path; on failure removes the temporary and returns why.
  [[nodiscard]] std::error_code commit();

 private:
  std::string path_, temp_;
  bool committed_ = false;
};

// Why an atomic write failed, for callers that word their own errors: the step, the temporary's
// name and the reason (the system's message, or "write failed").
class AtomicWriteError : public std::runtime_error {
 public:
  enum class Step { create, write, rename };
  AtomicWriteError(Step step, std::string temp, std::string reason);
  Step step;
  std::string temp, reason;
};

// Writes `path` through `write`, which fills a binary stream open on the temporary; the stream
// is closed and checked, then renamed onto `path`. Throws AtomicWriteError (or what `write`
// throws); the temporary is gone after every failure.
void write_file_atomic(const std::string& path, const std::function<void(std::ostream&)>& write);
void write_file_atomic(const std::string& path, std::string_view bytes);

}  // namespace tess::base
