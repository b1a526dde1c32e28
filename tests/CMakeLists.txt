include(doctest)

# Fast verification tests (single contacts, rigid bodies, input checks): seconds in total.
# CI also runs these under AddressSanitizer and UndefinedBehaviorSanitizer.
file(GLOB unit_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/unit/*.cpp)
add_executable(calidem_unit_tests main.cpp ${unit_sources})
target_link_libraries(calidem_unit_tests PRIVATE calidem_dem calidem_warnings doctest::doctest)
doctest_discover_tests(calidem_unit_tests TEST_PREFIX "unit:" ADD_LABELS 0 PROPERTIES LABELS "unit")

# System tests (collisions, settling, determinism across thread counts): tens of seconds.
file(GLOB system_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/system/*.cpp)
add_executable(calidem_system_tests main.cpp ${system_sources})
target_link_libraries(calidem_system_tests PRIVATE calidem_dem calidem_warnings doctest::doctest)
doctest_discover_tests(calidem_system_tests TEST_PREFIX "system:" ADD_LABELS 0 PROPERTIES LABELS "system")

# Command-line contracts: the program itself, run as a user would.
add_subdirectory(cli)
