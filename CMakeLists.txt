cmake_minimum_required(VERSION 3.25)
project(gmdem VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

# Portable release code: no -march=native, so binaries run on any x86-64-v2 machine.
# Hot kernels may add per-function target clones for wider SIMD with runtime dispatch.
set(CMAKE_CXX_FLAGS_RELEASE "-O3 -DNDEBUG -march=x86-64-v2")
option(GMDEM_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(GMDEM_BUILD_TESTS "Build the test suite" ON)
option(GMDEM_BUILD_BENCH "Build the benchmarks" ON)
option(GMDEM_FUZZ "Build libFuzzer targets (needs clang)" OFF)
option(GMDEM_PCH "Precompile the heavy third-party headers of the CLI and the tests (CLI11, GoogleTest, Beast)" ON)
# Each target's precompiled header: parsing CLI11, gmock or Beast once per target instead of once per file
# saves about a third of a cold build (docs/development.md, "Build time").
function(gmdem_precompile target)
  if(GMDEM_PCH)
    target_precompile_headers(${target} PRIVATE ${ARGN})
    # Through a precompiled header GCC 12 no longer treats libstdc++'s std::string code inlined at -O3 as a
    # system header's, and reports its -Wstringop-overflow and -Warray-bounds false positives there (the
    # family of the -Wrestrict ones below). Only the CLI and the tests are precompiled, so the engine and
    # the server keep both warnings.
    if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND CMAKE_CXX_COMPILER_VERSION VERSION_LESS 13)
      target_compile_options(${target} PRIVATE -Wno-stringop-overflow -Wno-array-bounds)
    endif()
  endif()
endfunction()
if(GMDEM_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

find_package(OpenMP REQUIRED COMPONENTS CXX)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(HDF5 REQUIRED COMPONENTS C)
find_package(Threads REQUIRED)
find_package(CLI11 REQUIRED)
find_package(SQLite3 REQUIRED)
find_package(Boost 1.74 REQUIRED)
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(NLopt 2.7 REQUIRED)  # libnlopt-dev: the analysis fits (engine/analysis/extension_fit.cpp)

# Warnings for project code only; third-party headers come in as SYSTEM includes.
add_library(gmdem_warnings INTERFACE)
target_compile_options(gmdem_warnings INTERFACE -Wall -Wextra -Wpedantic -Werror)
# GCC 12 reports -Wrestrict false positives inside libstdc++'s std::string at -O3 (GCC bug 105651).
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND CMAKE_CXX_COMPILER_VERSION VERSION_LESS 13)
  target_compile_options(gmdem_warnings INTERFACE -Wno-restrict)
endif()
# With the sanitizers' instrumentation GCC 12 reports -Wmaybe-uninitialized inside libstdc++'s std::regex
# (std::function members of _StateT) at -O1; the sanitizer build is for run-time checks, not warnings.
if(GMDEM_SANITIZE AND CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  target_compile_options(gmdem_warnings INTERFACE -Wno-maybe-uninitialized)
endif()

# Where the shared contract (JSON Schemas, OpenAPI) lives, for binaries run from the build tree.
set(GMDEM_SCHEMA_DIR "${CMAKE_SOURCE_DIR}/schemas")

add_subdirectory(engine)
add_subdirectory(server)
if(GMDEM_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
