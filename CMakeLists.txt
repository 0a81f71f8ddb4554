cmake_minimum_required(VERSION 3.20)
project(tessera VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(TESS_NATIVE "Compile for this machine's CPU (-march=native); the network's GEMMs need it" ON)
option(TESS_FUZZ "Build the libFuzzer harness (needs clang)" OFF)
option(TESS_SANITIZE "Build with address and undefined-behaviour sanitizers" OFF)

add_compile_options(-Wall -Wextra)
# The runtime's heavy half is a module the executable opens on first use (cli/lazy_runtime.hpp).
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
# Position-independent code may still inline within a file (as non-PIC code does), so the
# floating-point results stay those of the non-PIC build.
add_compile_options(-fno-semantic-interposition)
if(TESS_NATIVE)
  add_compile_options(-march=native)
endif()
if(TESS_SANITIZE OR TESS_FUZZ)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()
if(TESS_FUZZ)
  add_compile_options(-fsanitize=fuzzer-no-link)  # coverage for libFuzzer in every library
endif()

# Every dependency the project uses, found once here.
find_package(PkgConfig REQUIRED)
pkg_check_modules(ODE REQUIRED IMPORTED_TARGET ode)
pkg_check_modules(OSMESA REQUIRED IMPORTED_TARGET osmesa)
pkg_check_modules(IPOPT REQUIRED IMPORTED_TARGET ipopt)
pkg_check_modules(EDIT REQUIRED IMPORTED_TARGET libedit)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
# oneDNN (libdnnl-dev) runs the policy network's float GEMMs. Its CMake package also demands the
# OpenCL headers, which tessera does not use, so the library is found directly.
find_path(DNNL_INCLUDE_DIR oneapi/dnnl/dnnl.h REQUIRED)
find_library(DNNL_LIBRARY dnnl REQUIRED)
add_library(DNNL::dnnl UNKNOWN IMPORTED)
set_target_properties(DNNL::dnnl PROPERTIES IMPORTED_LOCATION ${DNNL_LIBRARY} INTERFACE_INCLUDE_DIRECTORIES ${DNNL_INCLUDE_DIR})
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs videoio)
find_package(HDF5 REQUIRED COMPONENTS C CXX)
find_package(Threads REQUIRED)
find_package(OpenMP)
find_package(GTest REQUIRED)
find_package(nlohmann_json 3.2 REQUIRED)

# The shared primitives first: every folder below links them.
add_subdirectory(runtime/base)
foreach(folder interpreter sim policy runtime)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${folder}/CMakeLists.txt)
    add_subdirectory(${folder})
  endif()
endforeach()

add_subdirectory(cli)

enable_testing()
add_subdirectory(tests)
