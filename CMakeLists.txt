cmake_minimum_required(VERSION 3.22)
project(sinsalign VERSION 0.2.0 LANGUAGES CXX)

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

# --- sanitizers and fuzzing (issue 16) ----------------------------------------------------------
# SINSALIGN_SANITIZE=ON (or "address"): ASan + UBSan on every target, float-cast-overflow
# included, no recovery (the first finding ends the process). "thread": ThreadSanitizer.
# SINSALIGN_FUZZ=ON (clang only): the libFuzzer targets in fuzz/, everything instrumented for
# coverage and built with ASan + UBSan; toml++ is compiled from its headers so that the fuzzer
# sees inside the parser too.
set(SINSALIGN_SANITIZE OFF CACHE STRING "OFF, ON/address (ASan+UBSan) or thread (TSan)")
option(SINSALIGN_FUZZ "build the libFuzzer targets (clang)" OFF)
set(SINSALIGN_ASAN_FLAGS -fsanitize=address,undefined,float-cast-overflow
    -fno-sanitize-recover=all -fno-omit-frame-pointer -g)
if(SINSALIGN_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "SINSALIGN_FUZZ needs clang (CXX=clang++-14)")
  endif()
  add_compile_options(${SINSALIGN_ASAN_FLAGS} -fsanitize=fuzzer-no-link -O1)
  add_link_options(${SINSALIGN_ASAN_FLAGS})
  add_compile_definitions(SINSALIGN_SANITIZE=1)
elseif(SINSALIGN_SANITIZE MATCHES "^(ON|on|On|1|address|TRUE|true)$")
  add_compile_options(${SINSALIGN_ASAN_FLAGS} -O1)
  add_link_options(${SINSALIGN_ASAN_FLAGS})
  add_compile_definitions(SINSALIGN_SANITIZE=1)
elseif(SINSALIGN_SANITIZE STREQUAL "thread")
  add_compile_options(-fsanitize=thread -fno-omit-frame-pointer -g -O1)
  add_link_options(-fsanitize=thread)
  add_compile_definitions(SINSALIGN_SANITIZE=1)
elseif(SINSALIGN_SANITIZE AND NOT SINSALIGN_SANITIZE MATCHES "^(OFF|off|0|FALSE|false)$")
  message(FATAL_ERROR "SINSALIGN_SANITIZE=${SINSALIGN_SANITIZE}: expected OFF, ON, address or thread")
endif()

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(tomlplusplus REQUIRED)
if(SINSALIGN_FUZZ)  # toml++ from its headers, instrumented, instead of the prebuilt library
  add_library(sinsalign_toml_headers INTERFACE)
  get_target_property(_toml_include tomlplusplus::tomlplusplus INTERFACE_INCLUDE_DIRECTORIES)
  target_include_directories(sinsalign_toml_headers INTERFACE ${_toml_include})
  target_compile_definitions(sinsalign_toml_headers INTERFACE TOML_HEADER_ONLY=1)
  set(SINSALIGN_TOML sinsalign_toml_headers)
else()
  set(SINSALIGN_TOML tomlplusplus::tomlplusplus)
endif()
find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(Threads REQUIRED)

# --- the three libraries: core <- estimator <- sim (docs/architecture.md) ----------------------
# The seam is enforced by the include roots: core and estimator compile against per-library roots
# generated in the build tree (build/include-core/sinsalign/core, build/include-estimator/
# sinsalign/{core,estimator}: symlinks into include/), so an estimator file that includes a sim
# header does not compile (test Layout.EstimatorCannotIncludeSim). The whole include/ is a
# public include directory only from sinsalign_sim on.
set(SINSALIGN_INCLUDE ${CMAKE_CURRENT_SOURCE_DIR}/include/sinsalign)
foreach(root core estimator)
  file(MAKE_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/include-${root}/sinsalign)
endforeach()
file(CREATE_LINK ${SINSALIGN_INCLUDE}/core
     ${CMAKE_CURRENT_BINARY_DIR}/include-core/sinsalign/core SYMBOLIC)
foreach(part core estimator)
  file(CREATE_LINK ${SINSALIGN_INCLUDE}/${part}
       ${CMAKE_CURRENT_BINARY_DIR}/include-estimator/sinsalign/${part} SYMBOLIC)
endforeach()

# core: quaternions, units, the Earth, NED angles, numerics. Eigen only.
file(GLOB_RECURSE SINSALIGN_CORE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/core/*.cpp)
add_library(sinsalign_core ${SINSALIGN_CORE_SOURCES})
target_include_directories(sinsalign_core PUBLIC ${CMAKE_CURRENT_BINARY_DIR}/include-core)
target_link_libraries(sinsalign_core PUBLIC Eigen3::Eigen)

# estimator: what an onboard computer runs (configuration, readings, filters, methods, pipeline,
# strapdown); it sees core and itself, never the simulation's truth.
file(GLOB_RECURSE SINSALIGN_ESTIMATOR_SOURCES CONFIGURE_DEPENDS
     ${CMAKE_CURRENT_SOURCE_DIR}/src/estimator/*.cpp)
add_library(sinsalign_estimator ${SINSALIGN_ESTIMATOR_SOURCES})
target_include_directories(sinsalign_estimator PUBLIC ${CMAKE_CURRENT_BINARY_DIR}/include-estimator)
target_link_libraries(sinsalign_estimator PUBLIC sinsalign_core)

# sim: truth, simulated sensors, sway, dispersions, flight truth, runs and Monte Carlo campaigns;
# it runs the estimator on simulated readings.
file(GLOB_RECURSE SINSALIGN_SIM_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/sim/*.cpp)
add_library(sinsalign_sim ${SINSALIGN_SIM_SOURCES})
target_include_directories(sinsalign_sim PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(sinsalign_sim PUBLIC sinsalign_estimator Threads::Threads)

# --- I/O library used by the CLI and the tests: TOML scenarios, JSON, CSV ----------------------
file(GLOB SINSALIGN_IO_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/apps/io/*.cpp)
add_library(sinsalign_io ${SINSALIGN_IO_SOURCES})
target_include_directories(sinsalign_io PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/apps)
target_link_libraries(sinsalign_io PUBLIC sinsalign_sim ${SINSALIGN_TOML}
                      nlohmann_json::nlohmann_json)
include(GNUInstallDirs)
# The plot tools: installed beside the binary as <prefix>/share/sinsalign/tools; the binary finds
# them relative to its own location (apps/io/tools_dir.cpp), falling back to the source tree.
set(SINSALIGN_INSTALL_TOOLS_DIR ${CMAKE_INSTALL_DATADIR}/sinsalign/tools)
file(RELATIVE_PATH SINSALIGN_TOOLS_FROM_BIN
     ${CMAKE_INSTALL_FULL_BINDIR} ${CMAKE_INSTALL_FULL_DATADIR}/sinsalign/tools)
target_compile_definitions(sinsalign_io PUBLIC
  SINSALIGN_TOOLS_DIR="${CMAKE_CURRENT_SOURCE_DIR}/tools"
  SINSALIGN_TOOLS_FROM_BIN="${SINSALIGN_TOOLS_FROM_BIN}"
  SINSALIGN_VERSION="${PROJECT_VERSION}")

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
target_compile_definitions(sinsalign PRIVATE SINSALIGN_VERSION="${PROJECT_VERSION}")

# --- install: the binary and its plot tools ---------------------------------------------------
install(TARGETS sinsalign RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(DIRECTORY tools/ DESTINATION ${SINSALIGN_INSTALL_TOOLS_DIR}
        FILES_MATCHING PATTERN "*.py")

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
    SINSALIGN_CLI="$<TARGET_FILE:sinsalign>"
    SINSALIGN_VERSION_FOR_TESTS="${PROJECT_VERSION}")
  if(MPIEXEC_EXECUTABLE)
    target_compile_definitions(sinsalign_tests PRIVATE SINSALIGN_MPIEXEC="${MPIEXEC_EXECUTABLE}")
  endif()
  add_dependencies(sinsalign_tests sinsalign)
  include(GoogleTest)
  gtest_discover_tests(sinsalign_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)

  # The seam, proved by the build (tests/layout/): a probe compiled with a library's own flags
  # (an object library linking it, built only by the test). Including a header of a library above
  # must fail with "not found" for that header; the controls, a header of the same library, must
  # compile, so that the failing probes fail for the right reason.
  set(_layout_missing "(No such file or directory|file not found)")
  foreach(probe estimator_includes_sim:sinsalign_estimator:EstimatorCannotIncludeSim:sim/truth
                estimator_includes_estimator:sinsalign_estimator:EstimatorIncludesEstimator:
                core_includes_estimator:sinsalign_core:CoreCannotIncludeEstimator:estimator/readings
                core_includes_core:sinsalign_core:CoreIncludesCore:)
    string(REPLACE ":" ";" probe "${probe}")
    list(GET probe 0 file)
    list(GET probe 1 lib)
    list(GET probe 2 name)
    list(LENGTH probe n)
    add_library(layout_${file} OBJECT EXCLUDE_FROM_ALL
                ${CMAKE_CURRENT_SOURCE_DIR}/tests/layout/${file}.cpp)
    target_link_libraries(layout_${file} PRIVATE ${lib})
    add_test(NAME Layout.${name}
             COMMAND ${CMAKE_COMMAND} --build ${CMAKE_CURRENT_BINARY_DIR} --target layout_${file})
    set_tests_properties(Layout.${name} PROPERTIES RESOURCE_LOCK layout_probes TIMEOUT 300)
    if(n GREATER 3)
      list(GET probe 3 header)
      if(header)
        set_tests_properties(Layout.${name} PROPERTIES PASS_REGULAR_EXPRESSION
                             "sinsalign/${header}[.]hpp[:' ]+${_layout_missing}")
      endif()
    endif()
  endforeach()

  # Every repository path README.md and docs/*.md name exists (tools/check_doc_paths.py); the
  # checker itself must find the three missing paths of its fixture.
  find_program(SINSALIGN_DOCS_PYTHON NAMES python3 PATHS /usr/bin NO_DEFAULT_PATH)
  find_program(SINSALIGN_DOCS_PYTHON NAMES python3)
  if(SINSALIGN_DOCS_PYTHON)
    add_test(NAME Docs.EveryPathNamedExists
             COMMAND ${SINSALIGN_DOCS_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/tools/check_doc_paths.py)
    add_test(NAME Docs.CheckerFindsMissingPaths
             COMMAND ${SINSALIGN_DOCS_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/tools/check_doc_paths.py
                     --files ${CMAKE_CURRENT_SOURCE_DIR}/tests/data/doc_paths_missing.md)
    set_tests_properties(Docs.CheckerFindsMissingPaths PROPERTIES PASS_REGULAR_EXPRESSION
      "no_such_header[.]hpp.*no_such_bare_header[.]hpp.*no_such_doc[.]md.*3 path[(]s[)] named")
  endif()
endif()

# --- fuzz targets (issue 16): fuzz/README.md ------------------------------------------------------
if(SINSALIGN_FUZZ)
  foreach(target fuzz_scenario fuzz_log)
    add_executable(${target} ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/${target}.cpp)
    target_link_libraries(${target} PRIVATE sinsalign_io)
    target_link_options(${target} PRIVATE -fsanitize=fuzzer)
  endforeach()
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

# --- Python module `sinsalign` (issue 14, docs/python.md) --------------------------------------
# Debian's pybind11 and Python (always /usr/bin/python3, never a pyenv one on the PATH). The
# module links the same static libraries as the CLI, so they are built position-independent.
if(NOT DEFINED Python_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "the Python the module is built for")
endif()
set(PYBIND11_FINDPYTHON ON)
find_package(pybind11 2.6 CONFIG QUIET)
include(CMakeDependentOption)
cmake_dependent_option(SINSALIGN_PYTHON "build the Python module sinsalign (pybind11)" ON
                       "pybind11_FOUND" OFF)
if(SINSALIGN_PYTHON)
  set_target_properties(sinsalign_core sinsalign_estimator sinsalign_sim sinsalign_io
                        PROPERTIES POSITION_INDEPENDENT_CODE ON)
  pybind11_add_module(sinsalign_python MODULE ${CMAKE_CURRENT_SOURCE_DIR}/python/sinsalign_module.cpp)
  set_target_properties(sinsalign_python PROPERTIES OUTPUT_NAME sinsalign
                        LIBRARY_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
  target_link_libraries(sinsalign_python PRIVATE sinsalign_io)
  target_compile_definitions(sinsalign_python PRIVATE SINSALIGN_VERSION="${PROJECT_VERSION}")
  # `cmake --install build` puts the module where Debian's python3 finds it (setup.sh symlinks
  # the built file instead, so that a rebuild is picked up without installing again).
  set(SINSALIGN_PYTHON_SITE "/usr/lib/python3/dist-packages" CACHE PATH
      "where `cmake --install` puts the Python module")
  install(TARGETS sinsalign_python LIBRARY DESTINATION ${SINSALIGN_PYTHON_SITE})
  if(BUILD_TESTING)
    add_test(NAME python_tests
             COMMAND ${Python_EXECUTABLE} -m pytest -q -p no:cacheprovider
                     ${CMAKE_CURRENT_SOURCE_DIR}/python/tests
             WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR})
    set_tests_properties(python_tests PROPERTIES TIMEOUT 900
      ENVIRONMENT "PYTHONPATH=${CMAKE_CURRENT_BINARY_DIR};SINSALIGN_CLI=$<TARGET_FILE:sinsalign>;SINSALIGN_SOURCE_DIR=${CMAKE_CURRENT_SOURCE_DIR};MPLBACKEND=Agg")
  endif()
endif()
