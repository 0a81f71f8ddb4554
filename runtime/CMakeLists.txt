# The native modules scripts call, one library each so a module builds and tests alone
# (design, data, report, experiment), and tess_runtime, which binds them to the language.
foreach(module design data report experiment)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/src/${module}/CMakeLists.txt)
    add_subdirectory(src/${module})
  endif()
endforeach()

file(GLOB bind_sources CONFIGURE_DEPENDS src/bind/*.cpp src/*.cpp)
add_library(tess_runtime STATIC ${bind_sources})
target_include_directories(tess_runtime PUBLIC include)
target_link_libraries(tess_runtime PUBLIC nlohmann_json::nlohmann_json)
foreach(dep tess_interpreter tess_sim tess_planner tess_policy
            tess_design tess_data tess_report tess_experiment)
  if(TARGET ${dep})
    target_link_libraries(tess_runtime PUBLIC ${dep})
  endif()
endforeach()
