# The MPI evaluation pool (calibration/pool/), label "mpi": the message encoding (doctest), and the
# program under `mpirun --oversubscribe -np 3` on the stand-in (pool_tests.py; seconds each):
# serial and pool reports equal in every number (calibrate, sensitivity), a worker killed mid-run
# (rerun replays, same report), a worker's non-simulation error (the job fails with its message).
# Release builds only (the sanitizer builds do not run MPI). Registered whenever the pool is
# built: without mpirun they fail, never skip.
add_executable(calidem_pool_tests ../main.cpp test_wire.cpp)
target_link_libraries(calidem_pool_tests PRIVATE calidem_pool calidem_warnings doctest::doctest)
doctest_discover_tests(calidem_pool_tests TEST_PREFIX "mpi:" ADD_LABELS 0 PROPERTIES LABELS "mpi")

if(NOT CMAKE_BUILD_TYPE STREQUAL "Release")
  message(STATUS "the mpirun tests (label mpi) are registered in Release builds only")
  return()
endif()
set(mpirun "${MPIEXEC_EXECUTABLE}")
if(NOT mpirun)
  set(mpirun mpirun) # not found at configure time: the tests fail, naming it
endif()
# The dispatcher itself: answers, failure kinds, identical requests computed once.
add_executable(calidem_pool_dispatch pool_dispatch.cpp)
target_link_libraries(calidem_pool_dispatch PRIVATE calidem_pool calidem_warnings)
add_test(NAME mpi:pool-dispatch
         COMMAND sh -c "rm -rf '${CMAKE_CURRENT_BINARY_DIR}/work/dispatch' && mkdir -p '${CMAKE_CURRENT_BINARY_DIR}/work/dispatch' && exec '${mpirun}' --oversubscribe -np 3 '$<TARGET_FILE:calidem_pool_dispatch>' '${CMAKE_CURRENT_BINARY_DIR}/work/dispatch'")
set_tests_properties(mpi:pool-dispatch PROPERTIES LABELS mpi TIMEOUT 120 RUN_SERIAL TRUE
                     ENVIRONMENT "OMPI_ALLOW_RUN_AS_ROOT=1;OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1")

find_package(Python3 COMPONENTS Interpreter REQUIRED)
foreach(t calibrate sensitivity kill-worker worker-error)
  add_test(NAME mpi:pool-${t}
           COMMAND ${Python3_EXECUTABLE} -B ${CMAKE_CURRENT_SOURCE_DIR}/pool_tests.py ${t} ${mpirun}
                   $<TARGET_FILE:calidem> ${CMAKE_CURRENT_BINARY_DIR}/work/${t}
           WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
  # Each runs three ranks on this machine's cores: one at a time.
  set_tests_properties(mpi:pool-${t} PROPERTIES LABELS mpi TIMEOUT 300 RUN_SERIAL TRUE)
endforeach()
