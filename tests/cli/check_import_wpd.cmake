# calidem import-wpd merges a WebPlotDigitizer CSV into a copy of a lab data file (--output) and
# leaves the input as it was.
#   cmake -DCALIDEM=... -DDATA=<lab data JSON> -DWORK=<scratch dir> -P check_import_wpd.cmake
file(REMOVE_RECURSE "${WORK}")
file(MAKE_DIRECTORY "${WORK}")
file(COPY "${DATA}" DESTINATION "${WORK}")
get_filename_component(name "${DATA}" NAME)
set(data "${WORK}/${name}")
file(READ "${data}" before)
file(WRITE "${WORK}/fig.csv" "17.9,4.4\n37.8,8.0\n")
set(out "${WORK}/merged.json")
execute_process(COMMAND "${CALIDEM}" import-wpd "${data}" "${WORK}/fig.csv" --mc=2.2 --uncertainty 0.2
                        --reference "thesis Figure 4.12" --output "${out}"
                RESULT_VARIABLE rc OUTPUT_VARIABLE stdout ERROR_VARIABLE err)
if(NOT rc EQUAL 0 OR NOT stdout MATCHES "added 2 flow-function points at MC 2.2 % to .*merged.json \\(reference 'thesis Figure 4.12'\\)")
  message(FATAL_ERROR "calidem import-wpd (${rc}): ${stdout} ${err}")
endif()
file(READ "${out}" merged)
string(FIND "${merged}" "thesis Figure 4.12" at)
if(at EQUAL -1)
  message(FATAL_ERROR "${out} does not hold the imported curve")
endif()
file(READ "${data}" after)
if(NOT before STREQUAL after)
  message(FATAL_ERROR "--output changed the input ${data}")
endif()
