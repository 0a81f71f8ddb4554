// Precise damage to a dataset file for the bad-file tests: edits through HDF5 (a missing key, a
// wrong dtype...) and raw byte edits (truncation, overwritten chunks).
#pragma once
#include <hdf5.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "hdf5_util.hpp"

namespace tess::data::testing {

// Opens `path` read-write, runs fn(file) and closes it.
template <class Fn>
void edit(const std::string& path, Fn&& fn) {
  Hdf5Lock lock;
  Handle file(H5Fopen(path.c_str(), H5F_ACC_RDWR, H5P_DEFAULT), path, "", "cannot open");
  fn(file.get());
}

inline void truncate_file(const std::string& path, std::uintmax_t size) {
  std::filesystem::resize_file(path, size);
}

inline void overwrite(const std::string& path, std::uintmax_t offset, std::size_t n, char byte) {
  std::fstream f(path, std::ios::in | std::ios::out | std::ios::binary);
  f.seekp(static_cast<std::streamoff>(offset));
  for (std::size_t i = 0; i < n; ++i) f.put(byte);
}

// File offset and size of chunk `index` of dataset `key`.
inline std::pair<haddr_t, hsize_t> chunk_location(const std::string& path, const std::string& key,
                                                  hsize_t index) {
  Hdf5Lock lock;
  Handle file(H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), path, "", "cannot open");
  Handle d(H5Dopen2(file, key.c_str(), H5P_DEFAULT), path, key, "cannot open");
  Handle space(H5Dget_space(d));
  hsize_t offset[4];
  unsigned mask = 0;
  haddr_t addr = 0;
  hsize_t size = 0;
  check(H5Dget_chunk_info(d, space, index, offset, &mask, &addr, &size), path, key,
        "no chunk info");
  return {addr, size};
}

}  // namespace tess::data::testing
