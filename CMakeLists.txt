cmake_minimum_required(VERSION 3.22)
project(kilonova VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(KILONOVA_BUILD_TESTS "Build the C++ unit tests" ON)
option(KILONOVA_NATIVE "Optimise for the build machine (-march=native)" ON)

add_compile_options(-Wall -Wextra -Wpedantic)
if(KILONOVA_NATIVE)
  add_compile_options($<$<CONFIG:Release>:-march=native>)
endif()

find_package(OpenMP REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(YAMLCPP REQUIRED IMPORTED_TARGET yaml-cpp)
pkg_check_modules(FMT REQUIRED IMPORTED_TARGET fmt)
find_package(nlohmann_json 3 REQUIRED)  # Debian: nlohmann-json3-dev (timings.json)
# MPI (domain decomposition and halo exchange, src/parallel/): on by default
# when an MPI compiler wrapper is found. Without it src/parallel/ runs as a
# single rank, so the serial build needs no MPI at all.
find_package(MPI COMPONENTS CXX QUIET)
option(KILONOVA_MPI "Build with MPI (src/parallel/)" ${MPI_CXX_FOUND})
if(KILONOVA_MPI AND NOT MPI_CXX_FOUND)
  message(FATAL_ERROR "KILONOVA_MPI=ON but no MPI C++ found (Debian: libopenmpi-dev)")
endif()
# Debian ships serial and MPI builds of HDF5 side by side; name the one we
# want explicitly so the alternatives system cannot switch it under us. With
# MPI, the OpenMPI build: the ranks write one snapshot or checkpoint together
# (MPI-IO, src/io/); it writes serial files as well.
# (Distinct prefixes: pkg-config's cached library paths of one must not be
# reused for the other when a build directory switches.)
if(KILONOVA_MPI)
  pkg_check_modules(HDF5_OPENMPI REQUIRED IMPORTED_TARGET hdf5-openmpi)
  set(KILONOVA_HDF5_TARGET PkgConfig::HDF5_OPENMPI)
else()
  pkg_check_modules(HDF5_SERIAL REQUIRED IMPORTED_TARGET hdf5-serial)
  set(KILONOVA_HDF5_TARGET PkgConfig::HDF5_SERIAL)
endif()

execute_process(COMMAND git describe --always --dirty
                WORKING_DIRECTORY ${CMAKE_SOURCE_DIR} OUTPUT_VARIABLE KILONOVA_GIT_COMMIT
                OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
if(NOT KILONOVA_GIT_COMMIT)
  set(KILONOVA_GIT_COMMIT unknown)
endif()
configure_file(src/core/version.hpp.in ${CMAKE_BINARY_DIR}/generated/kilonova/version.hpp @ONLY)

file(GLOB_RECURSE KILONOVA_LIB_SOURCES CONFIGURE_DEPENDS src/*.cpp)
list(FILTER KILONOVA_LIB_SOURCES EXCLUDE REGEX ".*/src/app/main\\.cpp$")
add_library(kilonova_lib STATIC ${KILONOVA_LIB_SOURCES})
target_include_directories(kilonova_lib PUBLIC src ${CMAKE_BINARY_DIR}/generated)
target_link_libraries(kilonova_lib PUBLIC OpenMP::OpenMP_CXX ${KILONOVA_HDF5_TARGET}
                                          PkgConfig::YAMLCPP PkgConfig::FMT
                                          nlohmann_json::nlohmann_json)
if(KILONOVA_MPI)
  target_link_libraries(kilonova_lib PUBLIC MPI::MPI_CXX)
  target_compile_definitions(kilonova_lib PUBLIC KILONOVA_HAVE_MPI=1 KILONOVA_PARALLEL_HDF5=1)
endif()

# Helmholtz EOS: the electron-positron free-energy table is generated at build
# time from the Fermi-Dirac integrals (a few seconds; nothing is downloaded).
# The generator compiles only the two sources it needs, so other library edits
# do not regenerate the table.
set(KILONOVA_HELMHOLTZ_TABLE ${CMAKE_BINARY_DIR}/data/helmholtz_table.bin)
target_compile_definitions(kilonova_lib PRIVATE
                           KILONOVA_HELMHOLTZ_TABLE_PATH="${KILONOVA_HELMHOLTZ_TABLE}")
add_executable(kilonova_helmholtz_table tools/helmholtz_table.cpp src/eos/helmholtz_fermi.cpp
                                        src/eos/helmholtz_table.cpp)
target_include_directories(kilonova_helmholtz_table PRIVATE src)
target_link_libraries(kilonova_helmholtz_table PRIVATE OpenMP::OpenMP_CXX)
add_custom_command(OUTPUT ${KILONOVA_HELMHOLTZ_TABLE}
                   COMMAND kilonova_helmholtz_table ${KILONOVA_HELMHOLTZ_TABLE}
                   DEPENDS kilonova_helmholtz_table
                   COMMENT "Generating the Helmholtz free-energy table")
add_custom_target(kilonova_helmholtz_table_data ALL DEPENDS ${KILONOVA_HELMHOLTZ_TABLE})

add_executable(kilonova src/app/main.cpp)
target_link_libraries(kilonova PRIVATE kilonova_lib)

# bench/: the machine's FMA peak and memory bandwidth, for the roofline.
add_executable(kilonova_roofline bench/roofline.cpp)
target_link_libraries(kilonova_roofline PRIVATE OpenMP::OpenMP_CXX PkgConfig::FMT)
# bench/: the cost of the halo's box test per particle and rank (docs/scaling.md).
add_executable(kilonova_halo_cost bench/halo_cost.cpp)
target_link_libraries(kilonova_halo_cost PRIVATE kilonova_lib)

if(KILONOVA_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  file(GLOB_RECURSE KILONOVA_UNIT_TESTS CONFIGURE_DEPENDS tests/unit/*.cpp)
  add_executable(kilonova_unit_tests ${KILONOVA_UNIT_TESTS})
  target_link_libraries(kilonova_unit_tests PRIVATE kilonova_lib GTest::gtest_main)
  target_compile_definitions(kilonova_unit_tests PRIVATE
                             KILONOVA_HELMHOLTZ_TABLE_PATH="${KILONOVA_HELMHOLTZ_TABLE}")
  add_dependencies(kilonova_unit_tests kilonova_helmholtz_table_data)
  include(GoogleTest)
  gtest_discover_tests(kilonova_unit_tests DISCOVERY_TIMEOUT 60)

  # tests/mpi/: the decomposition and halo exchange on 1-4 ranks (a single
  # rank, run directly, without MPI). Its own main holds the MpiSession.
  file(GLOB_RECURSE KILONOVA_MPI_TESTS CONFIGURE_DEPENDS tests/mpi/*.cpp)
  add_executable(kilonova_mpi_tests ${KILONOVA_MPI_TESTS})
  target_link_libraries(kilonova_mpi_tests PRIVATE kilonova_lib GTest::gtest)
  if(KILONOVA_MPI)
    foreach(ranks 1 2 3 4)
      add_test(NAME mpi_np${ranks}
               COMMAND ${MPIEXEC_EXECUTABLE} --oversubscribe ${MPIEXEC_NUMPROC_FLAG} ${ranks}
                       $<TARGET_FILE:kilonova_mpi_tests>)
      set_tests_properties(mpi_np${ranks} PROPERTIES TIMEOUT 300 PROCESSORS ${ranks} ENVIRONMENT
                           "OMPI_ALLOW_RUN_AS_ROOT=1;OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1")
    endforeach()
  else()
    add_test(NAME mpi_serial COMMAND kilonova_mpi_tests)
  endif()
endif()
