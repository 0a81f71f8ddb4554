# The executable's start: what it links, and the runtime module it opens on first use.
add_test(NAME cli/lazy_start COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/lazy_start_test.sh $<TARGET_FILE:tessera>)
set_tests_properties(cli/lazy_start PROPERTIES LABELS cli)
