# tess_experiment: evaluation of agents in forked workers, observation tokens, progress lines.
# A GLOB, so that files added to this folder later (cache, demo generation) join the library.
file(GLOB sources CONFIGURE_DEPENDS *.cpp)
add_library(tess_experiment STATIC ${sources})
target_include_directories(tess_experiment PUBLIC ${PROJECT_SOURCE_DIR}/runtime/include)
target_link_libraries(tess_experiment PUBLIC tess_sim tess_policy Threads::Threads)
