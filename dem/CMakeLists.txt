find_package(OpenSSL REQUIRED COMPONENTS Crypto) # SHA-256 (io/sha256.hpp)

add_library(calidem_dem
  contact/eepa.cpp
  clump.cpp
  insertion.cpp
  io/checkpoint.cpp
  io/durable_file.cpp
  io/hdf5_file.cpp
  io/run_record.cpp
  io/sealed_file.cpp
  io/sha256.cpp
  io/xdmf.cpp
  neighbor_list.cpp
  settle.cpp
  spatial_order.cpp
  world.cpp
)
target_include_directories(calidem_dem PUBLIC ${PROJECT_SOURCE_DIR})
target_compile_definitions(calidem_dem PRIVATE CALIDEM_VERSION="${PROJECT_VERSION}")
target_link_libraries(calidem_dem PUBLIC Eigen3::Eigen OpenMP::OpenMP_CXX nlohmann_json::nlohmann_json hdf5::hdf5
                                  PRIVATE OpenSSL::Crypto calidem_warnings)
