# data_tests: the dataset library's GoogleTest executable; robomimic_layout_check.py (Debian's
# h5py) checks a file that data_layout_sample writes from synthetic demos.
file(GLOB data_test_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
add_executable(data_tests ${data_test_sources})
target_link_libraries(data_tests PRIVATE tess_data Threads::Threads GTest::gtest GTest::gtest_main)
# The tamper helpers use the library's private HDF5 layer to make precisely damaged files.
target_include_directories(data_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}
                                              ${PROJECT_SOURCE_DIR}/runtime/data/src)
set_property(DIRECTORY PROPERTY LABELS runtime data)
gtest_discover_tests(data_tests DISCOVERY_TIMEOUT 60)

add_executable(data_layout_sample layout_sample.cpp)
target_link_libraries(data_layout_sample PRIVATE tess_data)
target_include_directories(data_layout_sample PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
set(sample ${CMAKE_CURRENT_BINARY_DIR}/layout_sample.hdf5)
add_test(NAME data.layout_sample COMMAND data_layout_sample ${sample})
set_tests_properties(data.layout_sample PROPERTIES FIXTURES_SETUP data_layout_sample)
add_test(NAME data.robomimic_layout_check
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/robomimic_layout_check.py
                 --self-test ${sample})
set_tests_properties(data.robomimic_layout_check PROPERTIES FIXTURES_REQUIRED data_layout_sample)
