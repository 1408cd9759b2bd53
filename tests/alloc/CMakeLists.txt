# Heap-allocation counting: the counting allocator replaces the global operator new and delete
# for the whole executable, so these tests are an executable of their own. They train in the
# simulator and on the experiment path (the model's scenario.hpp), so they need the
# simulator model.
if(TARGET qrecover_sim_model)
  qrecover_add_test(alloc.training_step test_training_step.cpp LABELS alloc)
  target_link_libraries(alloc.training_step PRIVATE qrecover_counting_allocator)
  target_include_directories(alloc.training_step PRIVATE
    "${PROJECT_SOURCE_DIR}/examples/simulator/cli")
else()
  message(STATUS "qrecover: alloc.training_step needs the simulator model (QRECOVER_BUILD_EXAMPLES)")
endif()

# Projecting onto a route (geometry/route.hpp), the per-step path of a robot driving one.
qrecover_add_test(alloc.route_project test_route_project.cpp LABELS alloc)
target_link_libraries(alloc.route_project PRIVATE qrecover_counting_allocator)
