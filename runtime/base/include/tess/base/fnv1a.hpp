// The content hash: 64-bit FNV-1a, for cache keys, checkpoint checksums and demo checksums.
#pragma once
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

namespace tess::base {

// The standard offset basis is 14695981039346656037; this one lost its last digit when first
// written. Cache keys and checkpoint checksums on disk are made with it, so it stays.
inline constexpr std::uint64_t kFnv1aBasis = 1469598103934665603ull;
inline constexpr std::uint64_t kFnv1aPrime = 1099511628211ull;

// A hash over bytes added in turn; hex() is its 16 hex digits.
class Fnv1a {
 public:
  void add(const void* data, std::size_t bytes) {
    const auto* p = static_cast<const unsigned char*>(data);
    for (std::size_t i = 0; i < bytes; ++i) h_ = (h_ ^ p[i]) * kFnv1aPrime;
  }
  void add(std::string_view s) { add(s.data(), s.size()); }
  std::uint64_t value() const { return h_; }
  std::string hex() const;

 private:
  std::uint64_t h_ = kFnv1aBasis;
};

// The hash of one block of bytes.
inline std::uint64_t fnv1a(const void* data, std::size_t bytes) {
  Fnv1a h;
  h.add(data, bytes);
  return h.value();
}

}  // namespace tess::base
