# experiment_bench: evaluation episodes per second (oracle and random policies, 1 and 2
# workers) and where an episode's time goes; run.sh prints the figures.
add_executable(experiment_bench experiment_bench.cpp)
target_link_libraries(experiment_bench PRIVATE tess_experiment)
target_include_directories(experiment_bench PRIVATE ${PROJECT_SOURCE_DIR}/tests/runtime/experiment)

# encoder_errors: position errors of pose encoders (pretrained, or trained with a policy) on a
# dataset's held-out demos; camera.md's tables of trained encoders come from it.
add_executable(encoder_errors encoder_errors.cpp)
target_link_libraries(encoder_errors PRIVATE tess_experiment)

# instruction_reliance: how much trained state policies' predictions at their demos' stage starts
# depend on the instruction (the loss when a slot names another level, as a multiple of it).
add_executable(instruction_reliance instruction_reliance.cpp)
target_link_libraries(instruction_reliance PRIVATE tess_experiment)
