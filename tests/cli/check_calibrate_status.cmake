# calidem calibrate stopped part-way says where it stands when restarted, and calidem status
# (text and JSON) counts what the history holds.
#   cmake -DCALIDEM=... -DSTUDY=<stand-in study> -DWORK=<scratch dir> -P check_calibrate_status.cmake
# (run from the source tree: the study names its lab data relative to it)
file(REMOVE_RECURSE "${WORK}")
set(runs "${WORK}/runs")
execute_process(COMMAND "${CALIDEM}" calibrate "${STUDY}" --runs "${runs}" --reports "${WORK}/reports"
                        --max-evaluations 5
                RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(NOT rc EQUAL 3)
  message(FATAL_ERROR "calidem calibrate --max-evaluations 5 should stop with status 3, gave ${rc}: ${out} ${err}")
endif()
execute_process(COMMAND "${CALIDEM}" calibrate "${STUDY}" --runs "${runs}" --reports "${WORK}/reports"
                        --max-evaluations 0
                RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(NOT out MATCHES "resuming: 5 evaluations recorded")
  message(FATAL_ERROR "a restarted calibration does not say it resumes from 5 evaluations: ${out} ${err}")
endif()
execute_process(COMMAND "${CALIDEM}" status "${STUDY}" --runs "${runs}"
                RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(NOT rc EQUAL 0 OR NOT out MATCHES "5 evaluations recorded of at most")
  message(FATAL_ERROR "calidem status (${rc}): ${out} ${err}")
endif()
execute_process(COMMAND "${CALIDEM}" status "${STUDY}" --runs "${runs}" --json 1
                RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
string(JSON recorded ERROR_VARIABLE e GET "${out}" evaluations recorded)
if(e OR NOT recorded EQUAL 5)
  message(FATAL_ERROR "calidem status --json 1: evaluations.recorded is '${recorded}' ${e}: ${out} ${err}")
endif()
