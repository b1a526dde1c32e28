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

# Figures and summary.md of a study report (scripts/plot_report.py; needs python3-matplotlib, so
# these fail, not skip, where it is missing). data/plot_report is a small real report (cases a and
# b, b a fidelity check against a) plus a case c that had not finished.
set(PLOT_DATA ${CLI_DIR}/data/plot_report)
set(PLOT_WORK ${CMAKE_CURRENT_BINARY_DIR}/plot)
add_test(NAME cli:plot
         COMMAND ${CMAKE_COMMAND} -DCALIDEM=$<TARGET_FILE:calidem> -DDATA=${PLOT_DATA} -DWORK=${PLOT_WORK}/plot
                 -P ${CLI_DIR}/check_plot.cmake)
# `calidem report` on the same runs draws the figures at its end (paths in the study are relative
# to the source root).
add_test(NAME cli:report-plots
         COMMAND ${CMAKE_COMMAND} -DCALIDEM=$<TARGET_FILE:calidem> -DSTUDY=${PLOT_DATA}/study.json
                 -DRUNS=${PLOT_DATA} -DCWD=${PROJECT_SOURCE_DIR} -DWORK=${PLOT_WORK}/report
                 -P ${CLI_DIR}/check_plot.cmake)
add_test(NAME cli:plot-not-json
         COMMAND ${CMAKE_COMMAND} -DCALIDEM=$<TARGET_FILE:calidem> -DDATA=${CLI_DIR}/data/plot_not_json
                 -DWORK=${PLOT_WORK}/not-json "-DEXPECT_ERROR=report.json:3: not valid JSON"
                 -P ${CLI_DIR}/check_plot.cmake)
add_test(NAME cli:plot-missing-field
         COMMAND ${CMAKE_COMMAND} -DCALIDEM=$<TARGET_FILE:calidem> -DDATA=${PLOT_DATA}
                 -DWORK=${PLOT_WORK}/missing-field -DREMOVE=cases,0,flow_function,slope
                 "-DEXPECT_ERROR=report.json: cases[0].flow_function.slope: missing" -P ${CLI_DIR}/check_plot.cmake)
add_test(NAME cli:plot-missing-summary
         COMMAND ${CMAKE_COMMAND} -DCALIDEM=$<TARGET_FILE:calidem> -DDATA=${PLOT_DATA}
                 -DWORK=${PLOT_WORK}/missing-summary -DDELETE=b/summary.json
                 "-DEXPECT_ERROR=b/summary.json: missing,case 'b' finished" -P ${CLI_DIR}/check_plot.cmake)
set_tests_properties(cli:plot cli:report-plots cli:plot-not-json cli:plot-missing-field
                     cli:plot-missing-summary PROPERTIES LABELS cli)
