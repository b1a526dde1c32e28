# doctest_discover_tests passes each test case's name to ctest through a CMake list: a ';' in a
# name splits it into two tests that each run no case and pass. Refuse such names.
#   cmake "-DBINARIES=a|b" -P check_test_names.cmake
string(REPLACE "|" ";" binaries "${BINARIES}")
foreach(bin ${binaries})
  execute_process(COMMAND "${bin}" --list-test-cases --no-version OUTPUT_VARIABLE out RESULT_VARIABLE rc)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "${bin} --list-test-cases failed (${rc})")
  endif()
  string(FIND "${out}" ";" at)
  if(NOT at EQUAL -1)
    message(FATAL_ERROR "${bin}: a test case name contains ';' (ctest would run no case for it):\n${out}")
  endif()
endforeach()
