# tess_data: robomimic-layout HDF5 datasets (write, validate on open, read, merge shards).
file(GLOB sources CONFIGURE_DEPENDS src/*.cpp)
add_library(tess_data STATIC ${sources})
target_include_directories(tess_data PUBLIC include)
target_link_libraries(tess_data PUBLIC tess_base hdf5::hdf5 hdf5::hdf5_cpp)
