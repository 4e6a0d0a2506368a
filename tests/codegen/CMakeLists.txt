# The deployable C controller, built with cc and compared with the simulator.
petune_add_test(test_export_c test_export_c.cpp)
target_link_libraries(test_export_c PRIVATE petune::codegen petune::io)
