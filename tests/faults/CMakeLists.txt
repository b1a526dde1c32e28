# Fault tests: the guarantees of issue 26 under kills, I/O errors, a full disk, damaged files and a
# second writer, run on the program itself (python3 standard library, strace). Label "faults";
# about 4 minutes on 2 cores (ctest -L faults -j2). Each test takes calidem, its scratch folder
# under the build tree and the fixture folders it compares against, and runs from the source root
# (the studies name their lab data relative to it). The mount tests (tmpfs, read-only bind) exit 77,
# skipped, where mount is not permitted.
find_package(Python3 COMPONENTS Interpreter)
if(NOT Python3_Interpreter_FOUND)
  message(STATUS "python3 not found: the fault tests (label faults) are not registered")
  return()
endif()

set(FAULTS_DIR ${CMAKE_CURRENT_SOURCE_DIR})
set(FAULTS_WORK ${CMAKE_CURRENT_BINARY_DIR}/work)
set(STANDIN_REF ${FAULTS_WORK}/reference-standin)
set(QUICKSTART_REF ${FAULTS_WORK}/reference-quickstart)

# faults_test(NAME SCRIPT [REFS folder...] [COST seconds] [PROPERTIES ...]); python3 -B: no
# __pycache__ in the source tree.
function(faults_test name script)
  cmake_parse_arguments(T "" "COST" "REFS;PROPERTIES" ${ARGN})
  add_test(NAME faults:${name}
           COMMAND ${Python3_EXECUTABLE} -B ${FAULTS_DIR}/${script} $<TARGET_FILE:calidem> ${FAULTS_WORK}/${name}
                   ${T_REFS}
           WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
  if(NOT T_COST)
    set(T_COST 10)
  endif()
  set_tests_properties(faults:${name} PROPERTIES LABELS faults SKIP_RETURN_CODE 77 TIMEOUT 600 COST ${T_COST}
                                                 ${T_PROPERTIES})
endfunction()

# A finding that a test records beside its own verdict (WORK/NAME/FILE), reported by a test of its
# own so that the first still says whether the rest held: must be empty.
function(faults_finding name of file)
  add_test(NAME faults:${name} COMMAND ${Python3_EXECUTABLE} -B ${FAULTS_DIR}/expect_empty.py
                                       ${FAULTS_WORK}/${of}/${file} ${name})
  set_tests_properties(faults:${name} PROPERTIES LABELS faults DEPENDS faults:${of} COST 0)
endfunction()

# Fixtures: the uninterrupted calibrations that the others compare against.
faults_test(reference-standin reference_standin.py COST 20 PROPERTIES FIXTURES_SETUP faults_standin)
faults_test(reference-quickstart reference_quickstart.py COST 200 PROPERTIES FIXTURES_SETUP faults_quickstart)

# The stand-in model (no EPT runs, only the history).
foreach(t kill-standin io-errors-standin full-disk-standin history-bitflips concurrent readonly-replay)
  string(REPLACE "-" "_" script ${t})
  set(cost 20)
  if(t STREQUAL "history-bitflips")
    set(cost 60)
  endif()
  faults_test(${t} ${script}.py REFS ${STANDIN_REF} COST ${cost} PROPERTIES FIXTURES_REQUIRED faults_standin)
endforeach()
faults_finding(io-error-after-rename io-errors-standin after_rename.txt)

# The real DEM EPT (studies/quickstart.json): run folders with JSON and HDF5 checkpoints.
foreach(t kill-quickstart io-errors-quickstart full-disk-quickstart damaged-evaluations)
  string(REPLACE "-" "_" script ${t})
  set(cost 30)
  if(t STREQUAL "kill-quickstart")
    set(cost 100)
  endif()
  faults_test(${t} ${script}.py REFS ${QUICKSTART_REF} COST ${cost} PROPERTIES FIXTURES_REQUIRED faults_quickstart)
endforeach()
faults_finding(kill-quickstart-bitwise kill-quickstart bitwise.txt)
faults_finding(io-errors-quickstart-bitwise io-errors-quickstart bitwise.txt)
