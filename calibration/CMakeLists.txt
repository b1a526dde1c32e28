# The calibration layer as a library, so that the tests link exactly what the program runs.
add_library(calidem_calibration
  data/lab_data.cpp
  data/wpd_import.cpp
  lab/cell.cpp
  lab/ept.cpp
  lab/k0.cpp
  lab/procedures.cpp
  lab/spec.cpp
  lab/stage.cpp
)
target_link_libraries(calidem_calibration PUBLIC calidem_dem PRIVATE calidem_warnings)

add_executable(calidem
  cli/main.cpp
  cli/bench.cpp
  cli/contact_curve.cpp
  cli/demo.cpp
  cli/lab_tests.cpp
)
target_link_libraries(calidem PRIVATE calidem_calibration calidem_dem calidem_warnings)
