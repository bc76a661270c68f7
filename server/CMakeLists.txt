# gmdemd: the job server. Everything but main.cpp goes into gmdem_server so tests can link it.
file(GLOB_RECURSE GMDEM_SERVER_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
list(FILTER GMDEM_SERVER_SOURCES EXCLUDE REGEX ".*/main\\.cpp$")
if(GMDEM_SERVER_SOURCES)
  add_library(gmdem_server STATIC ${GMDEM_SERVER_SOURCES})
  target_include_directories(gmdem_server PUBLIC ${PROJECT_SOURCE_DIR})
  target_include_directories(gmdem_server SYSTEM PUBLIC ${Boost_INCLUDE_DIRS})
  target_link_libraries(gmdem_server PUBLIC gmdem_engine SQLite::SQLite3 Threads::Threads PRIVATE gmdem_warnings)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/main.cpp)
    add_executable(gmdemd main.cpp)
    target_link_libraries(gmdemd PRIVATE gmdem_server CLI11::CLI11 gmdem_warnings)
  endif()
endif()

# Fuzzing (tests/fuzz/): coverage instrumentation for the code the fuzz targets reach.
if(GMDEM_FUZZ AND CMAKE_CXX_COMPILER_ID MATCHES "Clang" AND TARGET gmdem_server)
  target_compile_options(gmdem_server PRIVATE -fsanitize=fuzzer-no-link,address,undefined)
  target_compile_options(gmdem_engine PRIVATE -fsanitize=fuzzer-no-link,address,undefined)
endif()
