# tess_planner: per-stage Ipopt trajectory optimisation tracked through the OSC_POSE interface.
file(GLOB sources CONFIGURE_DEPENDS src/*.cpp)
add_library(tess_planner STATIC ${sources})
target_include_directories(tess_planner PUBLIC include)
target_link_libraries(tess_planner PUBLIC tess_sim PkgConfig::IPOPT)
