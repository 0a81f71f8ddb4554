# tess_policy: the Eigen flow-matching policy (layers, model, encoder, training, checkpoints).
file(GLOB_RECURSE sources CONFIGURE_DEPENDS src/*.cpp)
add_library(tess_policy STATIC ${sources})
target_include_directories(tess_policy PUBLIC include)
target_link_libraries(tess_policy PUBLIC tess_base Eigen3::Eigen PRIVATE DNNL::dnnl)
if(TARGET OpenMP::OpenMP_CXX)
  target_link_libraries(tess_policy PUBLIC OpenMP::OpenMP_CXX)
endif()
