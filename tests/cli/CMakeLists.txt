# Each CLI test runs `calidem` on files in this folder; see the add_test calls below.
set(CLI_DIR ${CMAKE_CURRENT_SOURCE_DIR})
