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
# 1e308 m printed a force of inf: an overlap must put the centres no closer than together.
add_test(NAME cli:contact-curve-overlap-range
         COMMAND ${CMAKE_COMMAND} -DCALIDEM=$<TARGET_FILE:calidem> -DPARAMS=${CLI_DIR}/contact_curve_params.json
                 -DOVERLAPS=${CLI_DIR}/contact_curve_huge_overlap.csv
                 "-DEXPECT_ERROR=contact_curve_huge_overlap.csv:3: overlap 1e308 m is outside the allowed range,(|overlap| <= radius_1 + radius_2)"
                 -P ${CLI_DIR}/check_contact_curve.cmake)
set_tests_properties(cli:contact-curve cli:contact-curve-unknown-key cli:contact-curve-missing-radius
                     cli:contact-curve-bad-line cli:contact-curve-argument-count cli:contact-curve-overlap-range
                     PROPERTIES LABELS cli)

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

# Calibration, moisture-map and sensitivity reports (plot_report.py tells them by their "format";
# the calibration history needs python3-h5py). data/plot_calibration: a tiny stand-in calibration
# (study.json; two moisture contents, k2 shared with a box reaching below k1, so two evaluations
# fail) with its history (a compact copy of the committed rows, same layout) and map.json;
# data/plot_map: the quickstart_standin map; data/plot_sensitivity: a small stand-in Morris + LHS.
set(CAL_DATA ${CLI_DIR}/data/plot_calibration)
add_test(NAME cli:plot-calibration
         COMMAND ${CMAKE_COMMAND} -DCALIDEM=$<TARGET_FILE:calidem> -DDATA=${CAL_DATA} -DWORK=${PLOT_WORK}/calibration
                 -DFIGURES=calibration_history,parameter_traces,fit_flow_function,fit_bulk_density_k0,moisture_map
                 "-DEXPECT_TEXT=# Calibration plot_calibration: summary,Total misfit **11540**,| 1 | `joint` | 10.14,| 4 | `joint` | 29.03,37 (2 failed),needs 0 < k1 <= k2,Surface energy map,History: "
                 -P ${CLI_DIR}/check_plot.cmake)
# Without its history the report alone still gives the fit and map figures, and summary.md says why
# the history figures are missing.
add_test(NAME cli:plot-calibration-no-history
         COMMAND ${CMAKE_COMMAND} -DCALIDEM=$<TARGET_FILE:calidem> -DDATA=${CAL_DATA}
                 -DWORK=${PLOT_WORK}/calibration-no-history -DDELETE=history.h5
                 -DFIGURES=fit_flow_function,fit_bulk_density_k0,moisture_map -DABSENT=calibration_history,parameter_traces
                 "-DEXPECT_TEXT=was not found,calibration history and parameter traces are not drawn,Total misfit"
                 -P ${CLI_DIR}/check_plot.cmake)
add_test(NAME cli:plot-calibration-missing-field
         COMMAND ${CMAKE_COMMAND} -DCALIDEM=$<TARGET_FILE:calidem> -DDATA=${CAL_DATA}
                 -DWORK=${PLOT_WORK}/calibration-missing-field -DREMOVE=moisture,1,parameters,surface_energy_J_m2
                 -DFIGURES=calibration_history
                 "-DEXPECT_ERROR=report.json: moisture[1].parameters.surface_energy_J_m2: missing"
                 -P ${CLI_DIR}/check_plot.cmake)
add_test(NAME cli:plot-map
         COMMAND ${CMAKE_COMMAND} -DCALIDEM=$<TARGET_FILE:calidem> -DDATA=${CLI_DIR}/data/plot_map
                 -DWORK=${PLOT_WORK}/map -DREPORT=map.json -DFIGURES=moisture_map -DSUMMARY=map_summary.md
                 "-DEXPECT_TEXT=# Surface energy map,supported on MC 1–6 %,saturating γ = a (1 − exp(−MC / b))"
                 -P ${CLI_DIR}/check_plot.cmake)
add_test(NAME cli:plot-sensitivity
         COMMAND ${CMAKE_COMMAND} -DCALIDEM=$<TARGET_FILE:calidem> -DDATA=${CLI_DIR}/data/plot_sensitivity
                 -DWORK=${PLOT_WORK}/sensitivity -DREPORT=sensitivity.json
                 -DFIGURES=sensitivity_morris,sensitivity_lhs
                 "-DEXPECT_TEXT=# Sensitivity plot_sensitivity: summary,## Morris (4 trajectories,Spearman rank correlation"
                 -P ${CLI_DIR}/check_plot.cmake)
# The same with one failed design point: its missing outputs drawn and tabled as absent, the
# effects left counted, the failure listed.
add_test(NAME cli:plot-sensitivity-failures
         COMMAND ${CMAKE_COMMAND} -DCALIDEM=$<TARGET_FILE:calidem> -DDATA=${CLI_DIR}/data/plot_sensitivity_failed
                 -DWORK=${PLOT_WORK}/sensitivity-failed -DREPORT=sensitivity.json
                 -DFIGURES=sensitivity_morris,sensitivity_lhs
                 "-DEXPECT_TEXT=## Failed design points (1),(3 of 4),— / —,a contact overlaps by 1.00055"
                 -P ${CLI_DIR}/check_plot.cmake)
# map.json and a prediction name the command and the commit that made them.
add_test(NAME cli:map-predict-provenance
         COMMAND ${CMAKE_COMMAND} -DCALIDEM=$<TARGET_FILE:calidem> -DDATA=${CAL_DATA} -DWORK=${PLOT_WORK}/map-predict
                 -DGIT_HEADER=${CMAKE_BINARY_DIR}/calibration/generated/git_commit.hpp -DMC=2
                 -P ${CLI_DIR}/check_map_predict.cmake)
set_tests_properties(cli:plot-calibration cli:plot-calibration-no-history cli:plot-calibration-missing-field
                     cli:plot-map cli:plot-sensitivity cli:plot-sensitivity-failures cli:map-predict-provenance
                     PROPERTIES LABELS cli)

# `calidem bench` with a thread list that repeats its last count: every entry must time the
# poured bed (before 826e803 the bed was handed over at the first entry equal to the last count,
# and the later entries timed an empty world).
add_test(NAME cli:bench-repeated-thread-count
         COMMAND $<TARGET_FILE:calidem> bench --workload A --spheres 500 --steps 5 --threads 1,2,1 --repeat 1)
set_tests_properties(cli:bench-repeated-thread-count PROPERTIES LABELS cli FAIL_REGULAR_EXPRESSION
                                                                 "workload A: 0 bodies")

# A calibration stopped part-way: restarted, it says where it stands; calidem status agrees.
add_test(NAME cli:calibrate-status
         COMMAND ${CMAKE_COMMAND} -DCALIDEM=$<TARGET_FILE:calidem> -DSTUDY=studies/quickstart_standin.json
                 -DWORK=${CMAKE_CURRENT_BINARY_DIR}/calibrate-status -P ${CLI_DIR}/check_calibrate_status.cmake
         WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
set_tests_properties(cli:calibrate-status PROPERTIES LABELS cli)
