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
# LIGGGHTS-PUBLIC's pull-off rule for capped light-load contacts (eepa_rules) against an
# independent port of its formula (scripts/peer/liggghts_eepa.py).
add_test(NAME cli:contact-curve-liggghts-rule
         COMMAND python3 ${CLI_DIR}/check_eepa_peer.py $<TARGET_FILE:calidem> ${PROJECT_SOURCE_DIR}
                 ${CMAKE_CURRENT_BINARY_DIR}/eepa_peer)
set_tests_properties(cli:contact-curve-liggghts-rule PROPERTIES LABELS cli)
set_tests_properties(cli:contact-curve cli:contact-curve-unknown-key cli:contact-curve-missing-radius
                     cli:contact-curve-bad-line cli:contact-curve-argument-count cli:contact-curve-overlap-range
                     PROPERTIES LABELS cli)

# The command line itself (CLI11, calibration/cli/options.hpp): help, option forms, and one error line
# naming the option and what it accepts, exit status 2.
function(cli_test name)
  cmake_parse_arguments(T "" "RC;CWD" "ARGS;OUT;ERR" ${ARGN}) # not PARSE_ARGV: it would escape the ;
  if(NOT DEFINED T_RC)
    set(T_RC 0)
  endif()
  if(NOT DEFINED T_CWD)
    set(T_CWD ${CMAKE_CURRENT_BINARY_DIR})
  endif()
  add_test(NAME cli:${name}
           COMMAND ${CMAKE_COMMAND} -DCALIDEM=$<TARGET_FILE:calidem> "-DARGS=${T_ARGS}" -DEXPECT_RC=${T_RC}
                   "-DEXPECT_OUT=${T_OUT}" "-DEXPECT_ERR=${T_ERR}" -DCWD=${T_CWD} -P ${CLI_DIR}/check_command.cmake)
  set_tests_properties(cli:${name} PROPERTIES LABELS cli)
endfunction()
cli_test(help ARGS help
         OUT "usage: calidem COMMAND;demo ;ept ;k0 ;report ;plot ;calibrate ;status ;map ;predict ;sensitivity ;contact-curve ;import-wpd ;bench ;help ")
cli_test(help-option ARGS --help OUT "usage: calidem COMMAND;calibrate ")
cli_test(no-command RC 2 ERR "usage: calidem COMMAND;calibrate ")
cli_test(unknown-command ARGS calibrat RC 2 ERR "calidem: unknown command 'calibrat'")
set(calibrate_help "usage: calidem calibrate STUDY.json [OPTIONS];STUDY.json;--runs DIR;--reports DIR;--max-evaluations N;integer in [0, 1000000000];--progress 0|1;--cores N")
cli_test(help-calibrate ARGS help calibrate OUT "${calibrate_help}")
cli_test(calibrate-help ARGS calibrate --help OUT "${calibrate_help}")
cli_test(calibrate-h ARGS calibrate STUDY.json -h OUT "${calibrate_help}")
cli_test(help-unknown-command ARGS help calibrat RC 2 ERR "calidem help: input error: COMMAND: expected one of demo,")
# Both option forms, integers written as 2e1 (as before CLI11), a repeated option taking its last value.
cli_test(option-equals ARGS demo --time=0.001 --bodies=2e1 --threads=1 --seed 3 --seed=4
         OUT "demo: 20 paired particles;at most 0.00 s of simulated time")
foreach(bad nan -1 inf 0 1e400)
  cli_test(demo-time-${bad} ARGS demo --time ${bad} RC 2
           ERR "calidem demo: input error: --time: expected a number in (0, 1000] s, got '${bad}'")
endforeach()
cli_test(demo-time-equals-negative ARGS demo --time=-1 RC 2 ERR "--time: expected a number in (0, 1000] s, got '-1'")
cli_test(demo-bodies-type ARGS demo --bodies many RC 2
         ERR "calidem demo: input error: --bodies: expected an integer in [1, 10000000], got 'many'")
cli_test(demo-bodies-fraction ARGS demo --bodies 1.5 RC 2 ERR "--bodies: expected an integer in [1, 10000000], got '1.5'")
cli_test(demo-threads-zero ARGS demo --threads 0 RC 2 ERR "--threads: expected an integer in [1, 1024], got '0'")
cli_test(demo-missing-value ARGS demo --time RC 2 ERR "calidem demo: input error: --time: needs a value (S: number in (0, 1000] s)")
cli_test(demo-unknown-option ARGS demo --colour red RC 2
         ERR "calidem demo: input error: --colour: unknown option (allowed: --bodies, --time, --threads, --seed")
cli_test(demo-extra-argument ARGS demo studies/x.json RC 2 ERR "calidem demo: input error: takes no arguments, got 1")
cli_test(calibrate-argument-count ARGS calibrate a.json b.json RC 2
         ERR "calidem calibrate: input error: expected 1 argument, STUDY.json, got 2")
cli_test(calibrate-max-evaluations-negative ARGS calibrate a.json --max-evaluations -5 RC 2
         ERR "--max-evaluations: expected an integer in [0, 1000000000], got '-5'")
cli_test(calibrate-progress-word ARGS calibrate a.json --progress yes RC 2 ERR "--progress: expected 0 or 1, got 'yes'")
# --threads-per-worker (the MPI pool's, cli/evaluation_pool.hpp): range-checked in every build; a
# plain run of a build with MPI says it is unused, one without MPI refuses it (before the study).
cli_test(calibrate-threads-per-worker-zero ARGS calibrate a.json --threads-per-worker 0 RC 2
         ERR "--threads-per-worker: expected an integer in [1, 4096], got '0'")
if(CALIDEM_HAVE_MPI)
  cli_test(predict-threads-per-worker-alone
           ARGS predict --map ${CLI_DIR}/data/plot_map/map.json --mc 3 --extrapolate 1 --threads-per-worker 2
           ERR "calidem: --threads-per-worker: no evaluation pool (not under mpirun with two or more ranks); ignored")
else()
  cli_test(predict-threads-per-worker-alone
           ARGS predict --map ${CLI_DIR}/data/plot_map/map.json --mc 3 --extrapolate 1 --threads-per-worker 2 RC 2
           ERR "calidem predict: input error: --threads-per-worker: this calidem was built without MPI")
endif()
cli_test(ept-quiet-value ARGS ept a.json --quiet 2 RC 2 ERR "calidem ept: input error: --quiet: expected 0 or 1, got '2'")
cli_test(predict-missing-map ARGS predict --mc 3 RC 2 ERR "calidem predict: input error: --map: required")
cli_test(predict-form ARGS predict --map m.json --mc 3 --form cubic RC 2
         ERR "--form: expected one of saturating, linear, got 'cubic'")
cli_test(predict-sigma1 ARGS predict --map m.json --mc 3 --sigma1 20,,40 RC 2
         ERR "--sigma1: expected comma-separated numbers, each in [0.1, 10000] kPa, got '20,,40'")
cli_test(predict-mc-range ARGS predict --map m.json --mc=nan RC 2 ERR "--mc: expected a number in [0, 100] %, got 'nan'")
cli_test(bench-threads-list ARGS bench --threads 1,0 RC 2
         ERR "--threads: expected an integer or comma-separated integers, each in [1, 1024], got '1,0'")
cli_test(bench-workload ARGS bench --workload C RC 2 ERR "--workload: expected one of A, B, got 'C'")
# A folder option given a regular file: an error naming the path, not "none yet".
cli_test(status-runs-file ARGS status studies/quickstart_standin.json --runs README.md RC 2 CWD ${PROJECT_SOURCE_DIR}
         ERR "calidem status: input error: --runs: 'README.md' exists and is not a folder")
cli_test(calibrate-reports-file ARGS calibrate studies/quickstart_standin.json --reports=README.md RC 2
         CWD ${PROJECT_SOURCE_DIR} ERR "--reports: 'README.md' exists and is not a folder")
cli_test(map-output-folder ARGS map report.json --output studies RC 2 CWD ${PROJECT_SOURCE_DIR}
         ERR "calidem map: input error: --output: 'studies' is a folder, expected a file")
# import-wpd: its command line (the merge itself is tested in tests/calibration/test_wpd_import.cpp).
cli_test(import-wpd-mc-range ARGS import-wpd a.json b.csv --mc 300 --uncertainty 0.2 RC 2
         ERR "calidem import-wpd: input error: --mc: expected a number in [0, 100] %, got '300'")
cli_test(import-wpd-missing-mc ARGS import-wpd a.json b.csv --uncertainty 0.2 RC 2 ERR "--mc: required")
cli_test(import-wpd-uncertainty ARGS import-wpd a.json b.csv --mc 3 --uncertainty 0 RC 2
         ERR "--uncertainty: expected a number in (0, 100000) kPa, got '0'")
cli_test(import-wpd-argument-count ARGS import-wpd a.json --mc 3 --uncertainty 0.2 RC 2
         ERR "expected 2 arguments, DATASET.json FLOW.csv, got 1")
cli_test(import-wpd-unknown-option ARGS import-wpd a.json b.csv --mc 3 --uncertainty 0.2 --colour red RC 2
         ERR "--colour: unknown option")
add_test(NAME cli:import-wpd
         COMMAND ${CMAKE_COMMAND} -DCALIDEM=$<TARGET_FILE:calidem> -DDATA=${PROJECT_SOURCE_DIR}/experiments_data/kprs.json
                 -DWORK=${CMAKE_CURRENT_BINARY_DIR}/import-wpd -P ${CLI_DIR}/check_import_wpd.cmake)
# docs/commands.md is up to date, and each command's help names every option it lists.
add_test(NAME cli:commands-md-up-to-date
         COMMAND ${CMAKE_COMMAND} -DCALIDEM=$<TARGET_FILE:calidem> -DDOC=${PROJECT_SOURCE_DIR}/docs/commands.md
                 -P ${CLI_DIR}/check_help.cmake)
set_tests_properties(cli:import-wpd cli:commands-md-up-to-date PROPERTIES LABELS cli)

# The documentation: reports/INDEX.md and its site copy docs/results-index.md are what
# scripts/report_index.py makes of the committed reports (the diff is printed when not), the
# README's relative links resolve, and the mkdocs site builds in strict mode (a broken link or a
# missing page fails; needs Debian mkdocs, so this fails, not skips, where it is missing).
find_package(Python3 COMPONENTS Interpreter REQUIRED)
find_program(MKDOCS mkdocs)
if(NOT MKDOCS)
  set(MKDOCS mkdocs) # the test then fails with "not found": run scripts/install-deps.sh
endif()
add_test(NAME cli:report-index-up-to-date
         COMMAND ${Python3_EXECUTABLE} scripts/report_index.py --check
         WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
add_test(NAME cli:readme-links
         COMMAND ${Python3_EXECUTABLE} scripts/check_links.py README.md
         WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
add_test(NAME cli:docs-site
         COMMAND ${MKDOCS} build --strict --quiet --config-file ${PROJECT_SOURCE_DIR}/mkdocs.yml
                 --site-dir ${CMAKE_CURRENT_BINARY_DIR}/site
         WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
set_tests_properties(cli:report-index-up-to-date cli:readme-links cli:docs-site PROPERTIES LABELS cli)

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
# The whole report is checked against its schema (docs/schemas/) before it is read: a key the
# figures do not use is still required (needs python3-jsonschema).
add_test(NAME cli:plot-schema
         COMMAND ${CMAKE_COMMAND} -DCALIDEM=$<TARGET_FILE:calidem> -DDATA=${PLOT_DATA}
                 -DWORK=${PLOT_WORK}/schema -DREMOVE=units
                 "-DEXPECT_ERROR=report.json: units: missing (schema docs/schemas/calidem-lab-test-study-report"
                 -P ${CLI_DIR}/check_plot.cmake)
set_tests_properties(cli:plot cli:report-plots cli:plot-not-json cli:plot-missing-field
                     cli:plot-missing-summary cli:plot-schema PROPERTIES LABELS cli)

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

# Every committed report is remade from the files committed beside it (runs/README.md), without
# computing, to the same numbers: the run folders are not in git, and a change of behaviour
# shows here. (kprs_surface_energy is not: its report predates a change of the local search;
# reports/kprs_surface_energy/README.md.)
# The calibrations' EPT run counts, which their reports predate, are the distinct run folders of
# their evaluations (docs/calibration.md, the table of shipped studies): kprs_joint 104 of 32 x 4
# moisture contents, kpbo_surface_energy 59 of its 85 evaluations.
foreach(replay "calibrate;kprs_joint;ept_runs_computed=104;ept_runs_reused=0"
               "calibrate;kpbo_surface_energy;ept_runs_computed=59;ept_runs_reused=0"
               "sensitivity;sensitivity" "report;paper_table2" "report;fidelity")
  list(GET replay 0 kind)
  list(GET replay 1 study)
  list(LENGTH replay n)
  set(expected "")
  if(n GREATER 2)
    list(SUBLIST replay 2 -1 expected)
  endif()
  add_test(NAME cli:replay-${study}
           COMMAND python3 ${CLI_DIR}/replay_report.py $<TARGET_FILE:calidem> ${PROJECT_SOURCE_DIR}
                   ${CMAKE_CURRENT_BINARY_DIR}/replay/${study} ${kind} studies/${study}.json reports/${study}
                   ${expected})
  set_tests_properties(cli:replay-${study} PROPERTIES LABELS cli)
endforeach()

# A report keeps each case's curves in curves.h5 (float32), not as JSON text: the values are the
# run's rounded to float32 and the rest of the summary is the run's (needs python3-h5py).
add_test(NAME cli:report-curves-file
         COMMAND sh -c "CALIDEM_PYTHON=/nonexistent '$<TARGET_FILE:calidem>' report '${PLOT_DATA}/study.json' --runs '${PLOT_DATA}' --output '${PLOT_WORK}/curves' >/dev/null && \$(command -v /usr/bin/python3 || command -v python3) '${CLI_DIR}/check_curves_file.py' '${PLOT_DATA}/a' '${PLOT_WORK}/curves/a'"
         WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
set_tests_properties(cli:report-curves-file PROPERTIES LABELS cli)

# The Bayesian search's posterior samples file, the corner plot drawn from it, and calidem predict's
# surface-energy interval and flow-function band, against numpy on the same samples (stand-in;
# needs python3-h5py, python3-numpy, python3-matplotlib).
add_test(NAME cli:posterior-outputs
         COMMAND sh -c "\$(command -v /usr/bin/python3 || command -v python3) '${CLI_DIR}/check_posterior_outputs.py' '$<TARGET_FILE:calidem>' '${PROJECT_SOURCE_DIR}' '${PLOT_WORK}/posterior'"
         WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
set_tests_properties(cli:posterior-outputs PROPERTIES LABELS cli)

# Every committed report file, and what calidem report, map, predict, and calibrate and
# sensitivity with the stand-in model, write now from the test data, against the JSON Schema of
# its format (docs/schemas/); the schemas must reject broken copies (needs python3-jsonschema).
add_test(NAME cli:report-schemas
         COMMAND sh -c "\$(command -v /usr/bin/python3 || command -v python3) '${CLI_DIR}/check_schemas.py' '${PROJECT_SOURCE_DIR}' '$<TARGET_FILE:calidem>' '${PLOT_WORK}/schemas'"
         WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
set_tests_properties(cli:report-schemas PROPERTIES LABELS cli)
