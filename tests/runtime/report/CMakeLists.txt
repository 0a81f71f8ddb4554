# report_tests: the plotting and page library, checked by reading its PNGs and HTML back.
file(GLOB report_test_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
add_executable(report_tests ${report_test_sources})
target_link_libraries(report_tests PRIVATE tess_report GTest::gtest GTest::gtest_main)
# canvas_test checks the library's internal drawing surface directly.
target_include_directories(report_tests PRIVATE ${PROJECT_SOURCE_DIR}/runtime/report/src)
# The demo test leaves every plot kind here for people to look at.
target_compile_definitions(report_tests PRIVATE
                           REPORT_DEMO_DIR="${CMAKE_CURRENT_BINARY_DIR}/demo")
set_property(DIRECTORY PROPERTY LABELS report)
gtest_discover_tests(report_tests DISCOVERY_TIMEOUT 60)
