# tess_sim: the ODE manipulation world, stages and outcomes, OSMesa cameras, oracle and episodes.
file(GLOB sources CONFIGURE_DEPENDS src/*.cpp)
add_library(tess_sim STATIC ${sources})
target_include_directories(tess_sim PUBLIC include)
target_link_libraries(tess_sim PUBLIC tess_base PkgConfig::ODE PkgConfig::OSMESA Eigen3::Eigen ${OpenCV_LIBS})
# The trajectory planner lives in sim/planner/ with its own target once it exists.
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/planner/CMakeLists.txt)
  add_subdirectory(planner)
endif()
