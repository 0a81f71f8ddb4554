# tess_experiment: the experiment's stages (demo shards, evaluation) with their spec files and
# cache, evaluation of agents in forked workers, observation tokens, progress lines.
file(GLOB sources CONFIGURE_DEPENDS src/*.cpp)
add_library(tess_experiment STATIC ${sources})
target_include_directories(tess_experiment PUBLIC include)
target_link_libraries(tess_experiment PUBLIC tess_base tess_sim tess_planner tess_policy tess_data tess_design
                                             nlohmann_json::nlohmann_json Threads::Threads)
