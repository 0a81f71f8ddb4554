// Lexicographic t-subsets of {0..n-1}.
#include "tess/design/combinations.hpp"

namespace tess::design {

std::vector<std::vector<int>> combinations(int n, int t) {
  std::vector<std::vector<int>> out;
  if (t < 0 || t > n) return out;
  std::vector<int> c(t);
  for (int i = 0; i < t; ++i) c[i] = i;
  while (true) {
    out.push_back(c);
    int i = t - 1;
    while (i >= 0 && c[i] == n - t + i) --i;
    if (i < 0) break;
    ++c[i];
    for (int j = i + 1; j < t; ++j) c[j] = c[j - 1] + 1;
  }
  return out;
}

}  // namespace tess::design
