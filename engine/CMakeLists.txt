# gmdem_engine: the DEM library (no HTTP, no SQLite). Sources are picked up by folder, so adding a
# file to core/, specimen/, protocol/, analysis/ or io/ needs no edit here.
file(GLOB_RECURSE GMDEM_ENGINE_SOURCES CONFIGURE_DEPENDS
  ${CMAKE_CURRENT_SOURCE_DIR}/core/*.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/specimen/*.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/protocol/*.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/analysis/*.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/io/*.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/version.cpp)
add_library(gmdem_engine STATIC ${GMDEM_ENGINE_SOURCES})
target_include_directories(gmdem_engine PUBLIC ${PROJECT_SOURCE_DIR})
target_include_directories(gmdem_engine SYSTEM PUBLIC ${HDF5_C_INCLUDE_DIRS})
target_link_libraries(gmdem_engine
  PUBLIC OpenMP::OpenMP_CXX nlohmann_json::nlohmann_json Eigen3::Eigen ${HDF5_C_LIBRARIES} Threads::Threads
  PRIVATE NLopt::nlopt gmdem_warnings)
# No fused multiply-add contraction in engine code (also where a wider -march would allow it): the slot
# kernels (scalar and AVX-512, core/bond_kernel.hpp) are bit-identical to the reference kernel only if every
# product is rounded before it is added.
target_compile_options(gmdem_engine PUBLIC -ffp-contract=off)
target_compile_definitions(gmdem_engine
  PUBLIC GMDEM_SCHEMA_DIR_DEFAULT="${GMDEM_SCHEMA_DIR}"
  PRIVATE GMDEM_VERSION_STRING="${PROJECT_VERSION}")

file(GLOB GMDEM_CLI_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cli/*.cpp)
if(GMDEM_CLI_SOURCES)
  add_executable(gmdem ${GMDEM_CLI_SOURCES})
  target_link_libraries(gmdem PRIVATE gmdem_engine CLI11::CLI11 gmdem_warnings)
  gmdem_precompile(gmdem <CLI/CLI.hpp> <nlohmann/json.hpp> <filesystem> <string> <vector>)
endif()
