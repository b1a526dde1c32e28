# The calibration layer as a library, so that the tests link exactly what the program runs.
find_package(NLopt CONFIG REQUIRED)

add_library(calidem_calibration
  calib/calibrate.cpp
  calib/evaluation_store.cpp
  calib/history.cpp
  calib/lab_test_model.cpp
  calib/map_fit.cpp
  calib/predict.cpp
  calib/problems.cpp
  calib/misfit.cpp
  calib/parameters.cpp
  calib/sensitivity.cpp
  calib/runs_lock.cpp
  calib/sensitivity_study.cpp
  calib/standin_model.cpp
  calib/status.cpp
  calib/study.cpp
  data/lab_data.cpp
  data/wpd_import.cpp
  lab/cell.cpp
  lab/ept.cpp
  lab/result_json.cpp
  lab/run_folder.cpp
  lab/k0.cpp
  lab/procedures.cpp
  lab/provenance.cpp
  lab/spec.cpp
  lab/study_cases.cpp
  lab/stage.cpp
  report/case_files.cpp
  report/study_report.cpp
)
target_link_libraries(calidem_calibration PUBLIC calidem_dem PRIVATE NLopt::nlopt calidem_warnings)

# The numerical core of the surrogate Bayesian search (issue 30): a Gaussian process on Eigen
# (hyperparameters fitted with NLopt) and an affine-invariant ensemble sampler. calidem_dem only
# for dem/random.hpp, the project's reproducible random numbers.
add_library(calidem_search
  search/ensemble_sampler.cpp
  search/gaussian_process.cpp
)
target_link_libraries(calidem_search PUBLIC calidem_dem PRIVATE NLopt::nlopt calidem_warnings)

# The command line: CLI11 (header-only) parses it; each cli/*.cpp registers one subcommand.
find_package(CLI11 CONFIG REQUIRED)
add_executable(calidem
  cli/main.cpp
  cli/archive.cpp
  cli/bench.cpp
  cli/calibrate.cpp
  cli/contact_curve.cpp
  cli/demo.cpp
  cli/help.cpp
  cli/import_wpd.cpp
  cli/lab_tests.cpp
  cli/map.cpp
  cli/options.cpp
  cli/plot.cpp
  cli/report.cpp
  cli/sensitivity.cpp
  cli/status.cpp
)
target_link_libraries(calidem PRIVATE calidem_calibration calidem_dem calidem_warnings CLI11::CLI11)
# `calidem plot` finds scripts/plot_report.py in the source tree it was built from.
target_compile_definitions(calidem PRIVATE CALIDEM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# The git commit of the build, for reports and run folders (regenerated at every build).
add_custom_target(calidem_git_commit
  COMMAND ${CMAKE_COMMAND} -DSRC=${PROJECT_SOURCE_DIR} -DOUT=${CMAKE_CURRENT_BINARY_DIR}/generated/git_commit.hpp
          -P ${PROJECT_SOURCE_DIR}/cmake/git_commit.cmake
  BYPRODUCTS ${CMAKE_CURRENT_BINARY_DIR}/generated/git_commit.hpp
  COMMENT "git commit")
add_dependencies(calidem_calibration calidem_git_commit)
target_include_directories(calidem_calibration PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/generated)
target_compile_definitions(calidem_calibration PRIVATE CALIDEM_VERSION="${PROJECT_VERSION}")
