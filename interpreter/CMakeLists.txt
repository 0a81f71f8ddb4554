# tess_interpreter: lexer, parser, evaluator, values, errors, REPL. Knows nothing of robots.
file(GLOB sources CONFIGURE_DEPENDS src/*.cpp)
if(NOT sources)
  return()
endif()
add_library(tess_interpreter STATIC ${sources})
target_include_directories(tess_interpreter PUBLIC include)
target_link_libraries(tess_interpreter PUBLIC Threads::Threads PRIVATE tess_base PkgConfig::EDIT)
