# Heap-allocation counting: the test replaces the global operator new and delete, so it is an
# executable of its own. It trains in the simulator too, so it needs the simulator model.
if(TARGET qrecover_sim_model)
  qrecover_add_test(alloc.training_step test_training_step.cpp LABELS alloc)
else()
  message(STATUS "qrecover: alloc.training_step needs the simulator model (QRECOVER_BUILD_EXAMPLES)")
endif()
