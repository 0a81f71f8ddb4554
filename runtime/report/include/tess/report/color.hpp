// Colours of the plots: the Okabe-Ito palette (distinguishable with every common colour-vision
// deficiency) and the few fixed greys the frames use.
#pragma once
#include <cstdint>

namespace tess::report {

struct Color {
  std::uint8_t r = 0, g = 0, b = 0;
  friend bool operator==(const Color&, const Color&) = default;
};

// Series colour i (cycles after 7): blue, vermillion, bluish green, orange, reddish purple,
// sky blue, yellow.
Color palette(int i);

namespace colors {
inline constexpr Color blue{0, 114, 178};
inline constexpr Color vermillion{213, 94, 0};
inline constexpr Color green{0, 158, 115};
inline constexpr Color orange{230, 159, 0};
inline constexpr Color purple{204, 121, 167};
inline constexpr Color sky{86, 180, 233};
inline constexpr Color yellow{240, 228, 66};
inline constexpr Color black{0, 0, 0};
inline constexpr Color white{255, 255, 255};
inline constexpr Color text{34, 34, 34};
inline constexpr Color grid{228, 228, 228};
inline constexpr Color axis{120, 120, 120};
// The outline of marked heatmap cells (training tuples): visible on every viridis colour.
inline constexpr Color marked{213, 94, 0};
// Heatmap cells that were not evaluated.
inline constexpr Color not_evaluated{214, 214, 214};
}  // namespace colors

}  // namespace tess::report
