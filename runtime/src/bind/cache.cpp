// Cache keys, the cache folder and derived seeds.
#include "tess/runtime/cache.hpp"

#include <cstdio>

#include "tess/experiment/workers.hpp"

namespace tess::runtime {

void Fnv1a::add(const void* data, std::size_t bytes) {
  const auto* p = static_cast<const unsigned char*>(data);
  for (std::size_t i = 0; i < bytes; ++i) h_ = (h_ ^ p[i]) * 1099511628211ull;
}

std::string Fnv1a::hex() const {
  char out[17];
  std::snprintf(out, sizeof out, "%016llx", static_cast<unsigned long long>(h_));
  return out;
}

std::string cache_key(const std::string& description) {
  Fnv1a h;
  h.add(std::string(kCacheVersion) + "\n");
  h.add(description);
  return h.hex();
}

std::filesystem::path cache_dir(const lang::Interpreter& in) {
  std::filesystem::path dir = std::filesystem::path(in.options().out_dir) / "cache";
  std::filesystem::create_directories(dir);
  return dir;
}

std::uint64_t derive_seed(std::uint64_t base, std::initializer_list<std::uint64_t> indices) {
  auto splitmix = [](std::uint64_t x) {
    x += 0x9e3779b97f4a7c15ull;
    x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ull;
    x = (x ^ (x >> 27)) * 0x94d049bb133111ebull;
    return x ^ (x >> 31);
  };
  std::uint64_t h = splitmix(base);
  for (std::uint64_t i : indices) h = splitmix(h ^ splitmix(i + 1));
  return h;
}

int jobs_of(const lang::Interpreter& in) {
  return in.options().jobs > 0 ? in.options().jobs : experiment::default_jobs();
}

}  // namespace tess::runtime
