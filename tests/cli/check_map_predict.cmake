# calidem map and calidem predict write files that say how they were made: the command as typed
# and the provenance of the program (its git commit, as the build recorded it in GIT_HEADER).
#   cmake -DCALIDEM=... -DDATA=<dir with report.json> -DWORK=<scratch dir> -DGIT_HEADER=<git_commit.hpp>
#         -DMC=<moisture content inside the report's range> -P check_map_predict.cmake
file(REMOVE_RECURSE "${WORK}")
file(MAKE_DIRECTORY "${WORK}")
file(READ "${GIT_HEADER}" header)
string(REGEX MATCH "CALIDEM_GIT_COMMIT \"([^\"]*)\"" _ "${header}")
set(built "${CMAKE_MATCH_1}")
if(built STREQUAL "")
  message(FATAL_ERROR "no CALIDEM_GIT_COMMIT in ${GIT_HEADER}")
endif()

function(check_file file want_command)
  file(READ "${file}" j)
  string(JSON command ERROR_VARIABLE e1 GET "${j}" command)
  string(JSON commit ERROR_VARIABLE e2 GET "${j}" provenance git_commit)
  string(JSON when ERROR_VARIABLE e3 GET "${j}" provenance time_utc)
  if(e1 OR e2 OR e3)
    message(FATAL_ERROR "${file}: command or provenance missing: ${e1} ${e2} ${e3}")
  endif()
  if(NOT command STREQUAL want_command)
    message(FATAL_ERROR "${file}: command is '${command}', expected '${want_command}'")
  endif()
  if(NOT commit STREQUAL built)
    message(FATAL_ERROR "${file}: provenance.git_commit is '${commit}', the program was built at '${built}'")
  endif()
endfunction()

set(map "${WORK}/map.json")
execute_process(COMMAND "${CALIDEM}" map "${DATA}/report.json" --output "${map}"
                RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "calidem map failed (${rc}): ${out} ${err}")
endif()
check_file("${map}" "calidem map ${DATA}/report.json --output ${map}")

set(prediction "${WORK}/prediction.json")
execute_process(COMMAND "${CALIDEM}" predict --map "${map}" --mc "${MC}" --output "${prediction}"
                RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "calidem predict failed (${rc}): ${out} ${err}")
endif()
check_file("${prediction}" "calidem predict --map ${map} --mc ${MC} --output ${prediction}")
file(READ "${prediction}" j)
string(JSON gamma GET "${j}" surface_energy_J_m2)
if(NOT gamma GREATER 0)
  message(FATAL_ERROR "${prediction}: surface_energy_J_m2 is '${gamma}'")
endif()
