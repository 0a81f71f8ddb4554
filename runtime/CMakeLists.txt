# The native modules scripts call. Each library has its own include/ folder and links only what
# it may depend on, so a header included across a layer it must not cross fails to compile:
#   design      nothing of the runtime
#   data        HDF5
#   report      OpenCV
#   experiment  sim, policy, data and design
#   bind        all of these and the interpreter (tess_runtime, the builtins scripts call)
foreach(module design data report experiment bind)
  add_subdirectory(${module})
endforeach()
