// Cache keys, the cache folder, derived seeds and the stage log.
#include "tess/experiment/cache.hpp"

#include <cstdio>

#include "tess/base/fnv1a.hpp"
#include "tess/base/seed.hpp"

namespace tess::experiment {

std::string cache_key(const std::string& description) {
  base::Fnv1a h;
  h.add(std::string(kCacheVersion) + "\n");
  h.add(description);
  return h.hex();
}

std::filesystem::path StageContext::cache_dir() const {
  std::filesystem::path dir = out_dir / "cache";
  std::filesystem::create_directories(dir);
  return dir;
}

std::uint64_t derive_seed(std::uint64_t base, std::initializer_list<std::uint64_t> indices) {
  using tess::base::splitmix64;  // `base` here is the parameter
  std::uint64_t h = splitmix64(base);
  for (std::uint64_t i : indices) h = splitmix64(h ^ splitmix64(i + 1));
  return h;
}

StageTimer::StageTimer(const StageContext& context, std::string stage, std::filesystem::path file,
                       int cores)
    : log_(context.log_stages ? context.out_dir / "stages.csv" : std::filesystem::path()),
      file_(std::move(file)),
      stage_(std::move(stage)),
      cores_(cores > 0 ? cores : context.jobs),
      start_(std::chrono::steady_clock::now()) {}

void StageTimer::write(const char* status, long items, const std::string& unit) const {
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  if (log_.empty()) return;
  const bool fresh = !std::filesystem::exists(log_);
  std::FILE* f = std::fopen(log_.string().c_str(), "a");
  if (!f) return;  // the log is a convenience; a read-only --out must not fail the run
  if (fresh) std::fputs("stage,file,status,items,unit,seconds,cores\n", f);
  std::fprintf(f, "%s,%s,%s,%ld,%s,%.2f,%d\n", stage_.c_str(), file_.filename().string().c_str(),
               status, items, unit.c_str(), seconds, cores_);
  std::fclose(f);
}

}  // namespace tess::experiment
