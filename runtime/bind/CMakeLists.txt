# tess_runtime: the builtins scripts call. It turns script arguments into calls on the libraries
# beside it and wraps their results as script values; install() registers them.
file(GLOB sources CONFIGURE_DEPENDS src/*.cpp)
add_library(tess_runtime STATIC ${sources})
target_include_directories(tess_runtime PUBLIC include)
target_link_libraries(tess_runtime PUBLIC tess_interpreter tess_sim tess_planner tess_policy
                                          tess_design tess_data tess_report tess_experiment
                                          nlohmann_json::nlohmann_json)
