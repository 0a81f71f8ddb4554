# tess_experiment: evaluation of agents in forked workers, observation tokens, progress lines.
file(GLOB sources CONFIGURE_DEPENDS src/*.cpp)
add_library(tess_experiment STATIC ${sources})
target_include_directories(tess_experiment PUBLIC include)
target_link_libraries(tess_experiment PUBLIC tess_base tess_sim tess_policy tess_data tess_design
                                             Threads::Threads)
