add_executable(calidem
  cli/main.cpp
  cli/bench.cpp
  cli/contact_curve.cpp
  cli/demo.cpp
)
target_link_libraries(calidem PRIVATE calidem_dem calidem_warnings)
