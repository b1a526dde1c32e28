include(doctest)

# Fast verification tests (single contacts, rigid bodies, input checks): seconds in total.
# CI also runs these under AddressSanitizer and UndefinedBehaviorSanitizer.
file(GLOB unit_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/unit/*.cpp)
add_executable(calidem_unit_tests main.cpp ${unit_sources})
target_link_libraries(calidem_unit_tests PRIVATE calidem_dem calidem_warnings doctest::doctest)
target_compile_definitions(calidem_unit_tests PRIVATE CALIDEM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
doctest_discover_tests(calidem_unit_tests TEST_PREFIX "unit:" ADD_LABELS 0 PROPERTIES LABELS "unit")

# System tests (collisions, settling, determinism across thread counts): tens of seconds.
file(GLOB system_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/system/*.cpp)
add_executable(calidem_system_tests main.cpp ${system_sources})
target_link_libraries(calidem_system_tests PRIVATE calidem_dem calidem_warnings doctest::doctest)
target_compile_definitions(calidem_system_tests PRIVATE CALIDEM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
doctest_discover_tests(calidem_system_tests TEST_PREFIX "system:" ADD_LABELS 0 PROPERTIES LABELS "system")

# Command-line contracts: the program itself, run as a user would.
add_subdirectory(cli)

# The guarantees of issue 26 under kills, I/O errors, a full disk, damaged files and a second
# writer (python3, strace): minutes, labelled "faults".
add_subdirectory(faults)

# The MPI evaluation pool (mpirun -np 3 on the stand-in, label "mpi"), where it is built.
if(CALIDEM_HAVE_MPI)
  add_subdirectory(mpi)
endif()

# Calibration layer (lab data loading and validation, importers, lab-test specs and study reports,
# and a 40-particle EPT that runs every stage): fast, so labelled "unit" and also run under the
# sanitizers. The tests read the shipped experiments_data/ files from the source tree.
file(GLOB calibration_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/calibration/*.cpp)
add_executable(calidem_calibration_tests main.cpp ${calibration_sources})
target_link_libraries(calidem_calibration_tests PRIVATE calidem_calibration calidem_warnings doctest::doctest)
target_compile_definitions(calidem_calibration_tests PRIVATE CALIDEM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
doctest_discover_tests(calidem_calibration_tests TEST_PREFIX "calibration:" ADD_LABELS 0 PROPERTIES LABELS "unit")

# Calibration machinery (study files, misfit, NLopt search with history and resume, map, sensitivity)
# on the analytic stand-in model: fast, so labelled "unit" and also run under the sanitizers.
file(GLOB calib_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/calib/*.cpp)
add_executable(calidem_calib_tests main.cpp ${calib_sources})
target_link_libraries(calidem_calib_tests PRIVATE calidem_calibration calidem_warnings doctest::doctest)
target_compile_definitions(calidem_calib_tests PRIVATE CALIDEM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
doctest_discover_tests(calidem_calib_tests TEST_PREFIX "calib:" ADD_LABELS 0 PROPERTIES LABELS "unit")

# Surrogate search components (Gaussian process, ensemble sampler), checked against scikit-learn
# and emcee (python3-sklearn, python3-emcee, run as /usr/bin/python3): seconds, labelled "unit".
file(GLOB search_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/search/*.cpp)
add_executable(calidem_search_tests main.cpp ${search_sources})
target_link_libraries(calidem_search_tests PRIVATE calidem_search calidem_warnings doctest::doctest)
target_compile_definitions(calidem_search_tests PRIVATE CALIDEM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
doctest_discover_tests(calidem_search_tests TEST_PREFIX "search:" ADD_LABELS 0 PROPERTIES LABELS "unit")

# Cost of the simulation records (a snapshot of 20,000 spheres, a time-series sample): prints the
# figures, asserts nothing. Not a test: run it by hand.
add_executable(calidem_bench_records bench_records.cpp)
target_link_libraries(calidem_bench_records PRIVATE calidem_dem calidem_warnings)

# Virtual lab tests at small scale (150 paired particles): seconds each, labelled "lab".
file(GLOB lab_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/lab/*.cpp)
add_executable(calidem_lab_tests main.cpp ${lab_sources})
target_link_libraries(calidem_lab_tests PRIVATE calidem_calibration calidem_warnings doctest::doctest)
target_compile_definitions(calidem_lab_tests PRIVATE CALIDEM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
doctest_discover_tests(calidem_lab_tests TEST_PREFIX "lab:" ADD_LABELS 0 PROPERTIES LABELS "lab")

# Cost of the crash-safe calibration history (a whole rewrite per append): prints the figures,
# asserts nothing. Not a test: run it by hand.
add_executable(calidem_bench_history bench_history.cpp)
target_link_libraries(calidem_bench_history PRIVATE calidem_calibration calidem_warnings)

# No test case name with a ';' (it would reach ctest as two tests that run nothing).
add_test(NAME cli:test-case-names
         COMMAND ${CMAKE_COMMAND}
                 "-DBINARIES=$<TARGET_FILE:calidem_unit_tests>|$<TARGET_FILE:calidem_system_tests>|$<TARGET_FILE:calidem_calibration_tests>|$<TARGET_FILE:calidem_calib_tests>|$<TARGET_FILE:calidem_lab_tests>|$<TARGET_FILE:calidem_search_tests>"
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/check_test_names.cmake)
set_tests_properties(cli:test-case-names PROPERTIES LABELS cli)
