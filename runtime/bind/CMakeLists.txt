# The builtins scripts call. They turn script arguments into calls on the libraries beside them
# and wrap the results as script values.
#   tess_runtime_light  spaces, designs and the advisor's predict and recommend; links only the
#                       interpreter and tess_design, so the tessera executable starts without
#                       the heavy libraries
#   tess_runtime        everything (tasks, demos, policies, results, reports) and install()
set(light_sources src/space_value.cpp src/design_value.cpp src/advisor_value.cpp
                  src/install_light.cpp)
add_library(tess_runtime_light STATIC ${light_sources})
target_include_directories(tess_runtime_light PUBLIC include)
target_link_libraries(tess_runtime_light PUBLIC tess_interpreter tess_design)

file(GLOB sources CONFIGURE_DEPENDS src/*.cpp)
list(TRANSFORM light_sources PREPEND ${CMAKE_CURRENT_SOURCE_DIR}/)
list(REMOVE_ITEM sources ${light_sources})
add_library(tess_runtime STATIC ${sources})
target_link_libraries(tess_runtime PUBLIC tess_runtime_light tess_sim tess_planner tess_policy
                                          tess_data tess_report tess_experiment
                                          nlohmann_json::nlohmann_json)
