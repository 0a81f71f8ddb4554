# tess_base: the primitives every library shares (random generator and seed mixing, content
# hash, atomic file writes, the Eigen include). It depends on nothing, so every folder may use it.
file(GLOB sources CONFIGURE_DEPENDS src/*.cpp)
add_library(tess_base STATIC ${sources})
target_include_directories(tess_base PUBLIC include)
