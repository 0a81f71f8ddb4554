// Writes a small dataset of synthetic demos for robomimic_layout_check.py. usage: PATH
#include <cstdio>

#include "synthetic.hpp"

int main(int argc, char** argv) {
  using namespace tess::data;
  if (argc != 2) {
    std::fprintf(stderr, "usage: %s PATH\n", argv[0]);
    return 2;
  }
  try {
    DatasetInfo info = testing::synthetic_info();
    WriteOptions options;
    options.valid_fraction = 0.2;
    DatasetWriter w(argv[1], info, options);
    for (int i = 0; i < 12; ++i)
      w.add(testing::synthetic_demo(i, testing::synthetic_tuple(i), {20 + i}));
    w.finish();
    std::printf("%s\n", Dataset::open(argv[1]).summary().c_str());
  } catch (const DataError& e) {
    std::fprintf(stderr, "%s\n", e.what());
    return 1;
  }
}
