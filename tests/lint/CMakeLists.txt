# The include rules of the tree (tests/lint/check_layers.py): core <- control <- hal <- daemon,
# hal's libraries and daemon's layers in their order. The second test makes the checker find each
# kind of breach in a small tree of its own, so a checker that passes everything fails.
find_package(Python3 REQUIRED COMPONENTS Interpreter)
add_test(NAME include_layers
         COMMAND Python3::Interpreter ${CMAKE_CURRENT_SOURCE_DIR}/check_layers.py ${CMAKE_SOURCE_DIR})
add_test(NAME include_layers_checker
         COMMAND Python3::Interpreter ${CMAKE_CURRENT_SOURCE_DIR}/check_layers_test.py)
set_tests_properties(include_layers include_layers_checker PROPERTIES LABELS unit)
