# tess_design: spaces with constraints, designs, coverage and shift diagnosis, and the coverage
# model that predicts success from coverage (Eigen); no other module.
file(GLOB sources CONFIGURE_DEPENDS src/*.cpp)
add_library(tess_design STATIC ${sources})
target_include_directories(tess_design PUBLIC include)
target_link_libraries(tess_design PUBLIC tess_base PRIVATE Eigen3::Eigen)
