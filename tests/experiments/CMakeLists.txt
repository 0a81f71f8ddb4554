# Whole-path checks of experiments that golden cases cannot express: killing and resuming a run,
# two runs sharing one cache at once, stages as handles run by forked workers,
# killing a worker of an evaluation, and reading a planned dataset with h5py the way robomimic does.
if(TARGET tessera)
  add_test(NAME experiments/kill_and_resume COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/resume_test.sh $<TARGET_FILE:tessera>)
  add_test(NAME experiments/robomimic_layout
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/robomimic_check.sh $<TARGET_FILE:tessera> ${PROJECT_SOURCE_DIR})
  add_test(NAME experiments/concurrent_runs COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/concurrent_test.sh $<TARGET_FILE:tessera>)
  add_test(NAME experiments/handles COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/handles_test.sh $<TARGET_FILE:tessera>)
  add_test(NAME experiments/plan
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/plan_test.sh $<TARGET_FILE:tessera> ${PROJECT_SOURCE_DIR}/tests/cluster/toy.tess
                   ${CMAKE_CURRENT_SOURCE_DIR}/plan_camera.tess)
  set_tests_properties(experiments/kill_and_resume experiments/robomimic_layout experiments/concurrent_runs
                       experiments/handles experiments/plan
                       PROPERTIES LABELS experiments)
endif()
