# Each CLI test runs `calidem` on files in this folder through check_*.cmake, which checks the
# exit code and the output contract (header, columns, branch names) or the error message.
set(CLI_DIR ${CMAKE_CURRENT_SOURCE_DIR})

# Load, unload through the adhesive branch, separate, reload past the old maximum, unload and
# reload along k2, then load past the maximum again.
add_test(NAME cli:contact-curve
         COMMAND ${CMAKE_COMMAND} -DCALIDEM=$<TARGET_FILE:calidem> -DPARAMS=${CLI_DIR}/contact_curve_params.json
                 -DOVERLAPS=${CLI_DIR}/contact_curve_overlaps.csv -DEXPECT_LINES=21
                 "-DEXPECT_BRANCHES=separated,loading,loading,loading,loading,loading,unloading,unloading,adhesive,adhesive,adhesive,separated,separated,loading,loading,loading,loading,unloading,unloading,loading"
                 -P ${CLI_DIR}/check_contact_curve.cmake)
add_test(NAME cli:contact-curve-unknown-key
         COMMAND ${CMAKE_COMMAND} -DCALIDEM=$<TARGET_FILE:calidem> -DPARAMS=${CLI_DIR}/contact_curve_unknown_key.json
                 -DOVERLAPS=${CLI_DIR}/contact_curve_overlaps.csv
                 "-DEXPECT_ERROR=contact_curve_unknown_key.json.poisson_ratio,unknown key"
                 -P ${CLI_DIR}/check_contact_curve.cmake)
add_test(NAME cli:contact-curve-missing-radius
         COMMAND ${CMAKE_COMMAND} -DCALIDEM=$<TARGET_FILE:calidem>
                 -DPARAMS=${CLI_DIR}/contact_curve_missing_radius.json -DOVERLAPS=${CLI_DIR}/contact_curve_overlaps.csv
                 -DEXPECT_ERROR=radius_2 -P ${CLI_DIR}/check_contact_curve.cmake)
add_test(NAME cli:contact-curve-bad-line
         COMMAND ${CMAKE_COMMAND} -DCALIDEM=$<TARGET_FILE:calidem> -DPARAMS=${CLI_DIR}/contact_curve_params.json
                 -DOVERLAPS=${CLI_DIR}/contact_curve_bad_line.csv -DEXPECT_ERROR=contact_curve_bad_line.csv:4
                 -P ${CLI_DIR}/check_contact_curve.cmake)
add_test(NAME cli:contact-curve-argument-count
         COMMAND ${CMAKE_COMMAND} -DCALIDEM=$<TARGET_FILE:calidem> -DPARAMS=${CLI_DIR}/contact_curve_params.json
                 "-DEXPECT_ERROR=expected 2 arguments" -P ${CLI_DIR}/check_contact_curve.cmake)
set_tests_properties(cli:contact-curve cli:contact-curve-unknown-key cli:contact-curve-missing-radius
                     cli:contact-curve-bad-line cli:contact-curve-argument-count PROPERTIES LABELS cli)
