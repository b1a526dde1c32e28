add_executable(calidem
  cli/main.cpp
  cli/contact_curve.cpp
)
target_link_libraries(calidem PRIVATE calidem_dem calidem_warnings)
