# The tessera executable, and the module holding the runtime's heavy half.
#
# tessera links the interpreter and the design library only, so `-e`, `check`, the REPL and
# the golden tests start without the ~250 shared libraries the simulator, renderer (OSMesa and
# its LLVM), planner, network, HDF5 and OpenCV bring. The first call of a heavy builtin opens
# tessera_runtime.so, which sits beside the executable.

# The heavy half's builtins (group, signature, doc), read from its own definitions.
add_executable(tessera_builtin_table builtin_table.cpp)
target_link_libraries(tessera_builtin_table PRIVATE tess_runtime)
set(heavy_table ${CMAKE_CURRENT_BINARY_DIR}/generated/heavy_builtins.inc)
file(MAKE_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/generated)
add_custom_command(OUTPUT ${heavy_table}
                   COMMAND tessera_builtin_table ${heavy_table}
                   DEPENDS tessera_builtin_table
                   COMMENT "Listing the runtime module's builtins")

add_library(tessera_runtime MODULE runtime_module.cpp)
target_link_libraries(tessera_runtime PRIVATE tess_runtime)
set_target_properties(tessera_runtime PROPERTIES PREFIX "" LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})

add_executable(tessera main.cpp golden.cpp reference.cpp lazy_runtime.cpp ${heavy_table})
target_include_directories(tessera PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/generated)
target_link_libraries(tessera PRIVATE tess_runtime_light ${CMAKE_DL_LIBS})
# The module's references to the interpreter and the design library bind to these copies.
set_target_properties(tessera PROPERTIES ENABLE_EXPORTS ON RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
add_dependencies(tessera tessera_runtime)
target_compile_definitions(tessera PRIVATE
  TESS_VERSION="${PROJECT_VERSION}"
  TESS_STDLIB_DIR="${PROJECT_SOURCE_DIR}/stdlib")
