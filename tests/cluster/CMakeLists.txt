add_test(NAME cluster/slurm_one_node COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/slurm_cluster_test.sh)
set_tests_properties(cluster/slurm_one_node PROPERTIES LABELS cluster TIMEOUT 150)
if(TARGET tessera)
  add_test(NAME cluster/slurm_experiment
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/slurm_experiment_test.sh $<TARGET_FILE:tessera>)
  set_tests_properties(cluster/slurm_experiment PROPERTIES LABELS cluster TIMEOUT 440)
endif()
