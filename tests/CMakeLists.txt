find_package(GTest REQUIRED)
include(GoogleTest)

# One executable per folder (gmdem_unit_tests, gmdem_integration_tests, gmdem_validate_tests): each links the
# engine once, not once per file; ctest still runs every test by itself (gtest_discover_tests).
function(gmdem_add_tests dir lib)
  # Every .cpp of the folder: its *_test.cpp files and the helpers they share (integration/http_client.cpp).
  file(GLOB srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/*.cpp)
  set(name gmdem_${dir}_tests)
  add_executable(${name} ${srcs})
  target_link_libraries(${name} PRIVATE ${lib} GTest::gtest GTest::gmock GTest::gtest_main gmdem_warnings)
  target_compile_definitions(${name} PRIVATE
    GMDEM_SOURCE_DIR="${PROJECT_SOURCE_DIR}" GMDEM_BINARY_DIR="${PROJECT_BINARY_DIR}")
  gmdem_precompile(${name} <gtest/gtest.h> <gmock/gmock.h> <nlohmann/json.hpp> <filesystem> <string> <vector>
    ${ARGN})
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 120 PROPERTIES TIMEOUT 900 LABELS ${dir})
endfunction()

gmdem_add_tests(unit gmdem_engine)
# The synthetic datasets of the discrepancy tests, as files (tests/validate/discrepancy_table.py runs them);
# built by make validate, not by make test.
add_executable(gmdem_synthetic_datasets EXCLUDE_FROM_ALL synthetic/write_synthetic_datasets.cpp)
target_include_directories(gmdem_synthetic_datasets PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(gmdem_synthetic_datasets PRIVATE nlohmann_json::nlohmann_json gmdem_warnings)

# Long validations (label "validate"): make validate runs them, make test leaves them out.
gmdem_add_tests(validate gmdem_engine)
if(TARGET gmdem_server)
  gmdem_add_tests(integration gmdem_server)
endif()

# Python client tests (standard library unittest) run against a real daemon.
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/client AND TARGET gmdemd)
  find_package(Python3 REQUIRED COMPONENTS Interpreter)
  add_test(NAME python_client
    COMMAND ${Python3_EXECUTABLE} -m unittest discover -s ${CMAKE_CURRENT_SOURCE_DIR}/client -t ${PROJECT_SOURCE_DIR} -v)
  set_tests_properties(python_client PROPERTIES TIMEOUT 900 LABELS client
    ENVIRONMENT "GMDEMD=$<TARGET_FILE:gmdemd>;GMDEM_CLI=$<TARGET_FILE:gmdem>;PYTHONPATH=${PROJECT_SOURCE_DIR}/client")
endif()

# make validate: the published HDPE curves analysed end to end through gmdemd and the client.
if(TARGET gmdemd AND TARGET gmdem)
  find_package(Python3 REQUIRED COMPONENTS Interpreter)
  add_test(NAME published_curves_end_to_end
    COMMAND ${Python3_EXECUTABLE} -m unittest tests.validate.test_published_curves -v
    WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
  set_tests_properties(published_curves_end_to_end PROPERTIES TIMEOUT 1800 LABELS validate
    ENVIRONMENT "GMDEMD=$<TARGET_FILE:gmdemd>;GMDEM_CLI=$<TARGET_FILE:gmdem>;PYTHONPATH=${PROJECT_SOURCE_DIR}/client")
endif()

# make validate: the whole discrepancy analysis over 50 datasets of the Johnson-Cook family (about 4 min on 2
# cores) and of the Eyring family, whose yield drop the bilinear bond cannot follow (about 22 min), each held
# to its bars: false naming, power, interval coverage (docs/discrepancy.md).
if(TARGET gmdem)
  find_package(Python3 REQUIRED COMPONENTS Interpreter)
  foreach(family IN ITEMS johnson_cook eyring)
    set(short ${family})
    if(family STREQUAL "johnson_cook")
      set(short jc)
    endif()
    add_test(NAME discrepancy_power_${family}
      COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/validate/discrepancy_power.py ${PROJECT_BINARY_DIR}
        --family ${short} --seeds 10 --jobs 2 --check
      WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
    set_tests_properties(discrepancy_power_${family} PROPERTIES TIMEOUT 7200 LABELS validate RUN_SERIAL TRUE)
  endforeach()
endif()

# gmdemd --executor slurm against a real single-node Slurm that the test starts itself (tests/slurm/).
if(TARGET gmdemd AND TARGET gmdem)
  find_package(Python3 REQUIRED COMPONENTS Interpreter)
  add_test(NAME slurm_executor
    COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/slurm/test_slurm_executor.py -v
    WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
  set_tests_properties(slurm_executor PROPERTIES TIMEOUT 900 LABELS slurm RUN_SERIAL TRUE
    ENVIRONMENT "GMDEMD=$<TARGET_FILE:gmdemd>;GMDEM_CLI=$<TARGET_FILE:gmdem>;PYTHONPATH=${PROJECT_SOURCE_DIR}/client")
endif()

if(GMDEM_BUILD_BENCH AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/bench/CMakeLists.txt)
  add_subdirectory(bench)
endif()
if(GMDEM_FUZZ AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/CMakeLists.txt)
  add_subdirectory(fuzz)
endif()

# docker/Dockerfile copies what this build makes and its runtime stage has every library the binaries need.
if(TARGET gmdemd AND TARGET gmdem)
  find_package(Python3 REQUIRED COMPONENTS Interpreter)
  add_test(NAME dockerfile_paths
    COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/docker/check_dockerfile.py ${PROJECT_SOURCE_DIR} ${PROJECT_BINARY_DIR})
  set_tests_properties(dockerfile_paths PROPERTIES LABELS docker)
endif()

# README.md and docs/ name only files that exist, the README's command blocks parse and its job files pass
# gmdem validate (tests/docs/check_docs.py).
if(TARGET gmdem)
  find_package(Python3 REQUIRED COMPONENTS Interpreter)
  add_test(NAME docs_links
    COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/docs/check_docs.py --root ${PROJECT_SOURCE_DIR}
            --gmdem $<TARGET_FILE:gmdem>)
  set_tests_properties(docs_links PROPERTIES LABELS docs TIMEOUT 120)
  # The checker itself, on made-up pages with one failure of each kind.
  add_test(NAME docs_checker
    COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/docs/test_check_docs.py -v)
  set_tests_properties(docs_checker PROPERTIES LABELS docs TIMEOUT 60)
endif()
