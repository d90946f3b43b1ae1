cmake_minimum_required(VERSION 3.22)
project(sinsalign VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()
# Plain IEEE double arithmetic: no -ffast-math, no FMA contraction, so that the same inputs give
# the same bits on every build of the same machine type.
add_compile_options(-Wall -Wextra -Wpedantic -ffp-contract=off)

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(tomlplusplus REQUIRED)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(Threads REQUIRED)

# --- core library: Eigen only, no files, no terminal -------------------------------------------
file(GLOB_RECURSE SINSALIGN_CORE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(sinsalign_core ${SINSALIGN_CORE_SOURCES})
target_include_directories(sinsalign_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(sinsalign_core PUBLIC Eigen3::Eigen Threads::Threads)

# --- I/O library used by the CLI and the tests: TOML scenarios, JSON, CSV ----------------------
file(GLOB SINSALIGN_IO_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/apps/io/*.cpp)
add_library(sinsalign_io ${SINSALIGN_IO_SOURCES})
target_include_directories(sinsalign_io PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/apps)
target_link_libraries(sinsalign_io PUBLIC sinsalign_core tomlplusplus::tomlplusplus
                      nlohmann_json::nlohmann_json)
target_compile_definitions(sinsalign_io PUBLIC
  SINSALIGN_TOOLS_DIR="${CMAKE_CURRENT_SOURCE_DIR}/tools")

# --- campaigns over MPI ranks (issue 15): only the CLI links MPI; without it, one rank ---------
find_package(MPI COMPONENTS CXX QUIET)
file(GLOB SINSALIGN_MPI_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/apps/mpi/*.cpp)
add_library(sinsalign_mpi ${SINSALIGN_MPI_SOURCES})
target_link_libraries(sinsalign_mpi PUBLIC sinsalign_io)
if(MPI_CXX_FOUND)
  target_link_libraries(sinsalign_mpi PUBLIC MPI::MPI_CXX)
  target_compile_definitions(sinsalign_mpi PUBLIC SINSALIGN_HAVE_MPI=1)
  message(STATUS "sinsalign: MPI found (${MPI_CXX_LIBRARY_VERSION_STRING}); campaigns run over ranks")
else()
  message(STATUS "sinsalign: MPI not found; the CLI runs as one rank")
endif()

# --- the command-line tool ----------------------------------------------------------------------
file(GLOB SINSALIGN_CLI_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/apps/cli/*.cpp)
add_executable(sinsalign ${SINSALIGN_CLI_SOURCES})
target_link_libraries(sinsalign PRIVATE sinsalign_io sinsalign_mpi CLI11::CLI11)

# --- tests --------------------------------------------------------------------------------------
include(CTest)
if(BUILD_TESTING)
  find_package(GTest REQUIRED)
  file(GLOB SINSALIGN_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/tests/*.cpp)
  add_executable(sinsalign_tests ${SINSALIGN_TEST_SOURCES})
  target_link_libraries(sinsalign_tests PRIVATE sinsalign_io GTest::gtest GTest::gtest_main
                        Threads::Threads)
  target_compile_definitions(sinsalign_tests PRIVATE
    SINSALIGN_SOURCE_DIR="${CMAKE_CURRENT_SOURCE_DIR}"
    SINSALIGN_CLI="$<TARGET_FILE:sinsalign>")
  if(MPIEXEC_EXECUTABLE)
    target_compile_definitions(sinsalign_tests PRIVATE SINSALIGN_MPIEXEC="${MPIEXEC_EXECUTABLE}")
  endif()
  add_dependencies(sinsalign_tests sinsalign)
  include(GoogleTest)
  gtest_discover_tests(sinsalign_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
endif()

# --- benchmarks ---------------------------------------------------------------------------------
find_package(benchmark QUIET)
if(benchmark_FOUND)
  file(GLOB SINSALIGN_BENCH_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/bench/*.cpp)
  if(SINSALIGN_BENCH_SOURCES)
    add_executable(sinsalign_bench ${SINSALIGN_BENCH_SOURCES})
    target_link_libraries(sinsalign_bench PRIVATE sinsalign_io benchmark::benchmark
                          benchmark::benchmark_main)
    target_compile_definitions(sinsalign_bench PRIVATE
      SINSALIGN_SOURCE_DIR="${CMAKE_CURRENT_SOURCE_DIR}")
  endif()
endif()
