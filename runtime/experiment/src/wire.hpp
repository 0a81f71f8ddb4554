// Byte strings for results crossing from a worker process: PODs and strings appended in order
// and read back in the same order; a short or overlong string is an error, not garbage.
#pragma once
#include <cstring>
#include <stdexcept>
#include <string>
#include <type_traits>

namespace tess::experiment {

class WireWriter {
 public:
  template <class T>
  void put(const T& v) {
    static_assert(std::is_trivially_copyable_v<T>);
    out_.append(reinterpret_cast<const char*>(&v), sizeof v);
  }
  void put_string(const std::string& s) {
    put(static_cast<std::uint64_t>(s.size()));
    out_ += s;
  }
  std::string take() { return std::move(out_); }

 private:
  std::string out_;
};

class WireReader {
 public:
  explicit WireReader(const std::string& in) : in_(in) {}
  template <class T>
  T get() {
    static_assert(std::is_trivially_copyable_v<T>);
    need(sizeof(T));
    T v;
    std::memcpy(&v, in_.data() + pos_, sizeof v);
    pos_ += sizeof v;
    return v;
  }
  std::string get_string() {
    const auto n = get<std::uint64_t>();
    need(n);
    std::string s = in_.substr(pos_, n);
    pos_ += n;
    return s;
  }
  void expect_end() const {
    if (pos_ != in_.size())
      throw std::runtime_error("worker result: " + std::to_string(in_.size() - pos_) +
                               " bytes left over");
  }

 private:
  void need(std::size_t n) const {
    if (in_.size() - pos_ < n) throw std::runtime_error("worker result: truncated");
  }
  const std::string& in_;
  std::size_t pos_ = 0;
};

}  // namespace tess::experiment
