cmake_minimum_required(VERSION 3.20)
project(calidem VERSION 0.1.0 LANGUAGES C CXX) # C: FindHDF5 compiles a C probe

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(CALIDEM_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(CALIDEM_NATIVE "Optimise for the build machine's CPU (-march=native)" OFF)

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(OpenMP REQUIRED)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(doctest REQUIRED)
find_package(HDF5 REQUIRED COMPONENTS C)

add_library(calidem_warnings INTERFACE)
target_compile_options(calidem_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow -Wconversion -Wno-sign-conversion
                                                  -Wno-restrict) # GCC 12 false positives in std::string
# sqrt becomes one instruction instead of an instruction, a test and a library call that would set
# errno for a negative argument (nothing here reads errno). Results are unchanged: sqrt is
# correctly rounded either way.
target_compile_options(calidem_warnings INTERFACE -fno-math-errno)
if(CALIDEM_SANITIZE)
  # No recover: any report fails the test that triggered it.
  target_compile_options(calidem_warnings INTERFACE -fsanitize=address,undefined -fno-sanitize-recover=all
                                                    -fno-omit-frame-pointer)
  target_link_options(calidem_warnings INTERFACE -fsanitize=address,undefined)
endif()
if(CALIDEM_NATIVE)
  target_compile_options(calidem_warnings INTERFACE -march=native)
endif()

add_subdirectory(dem)
add_subdirectory(calibration)

include(CTest)
if(BUILD_TESTING)
  add_subdirectory(tests)
endif()
