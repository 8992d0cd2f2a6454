cmake_minimum_required(VERSION 3.18)
project(seapkm VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(SEAPKM_BUILD_PYTHON "Build the Python module (set by pip install)" OFF)
option(SEAPKM_BUILD_TESTS "Build the C++ tests" OFF)
option(SEAPKM_BUILD_BENCHMARKS "Build the C++ benchmarks" OFF)
option(SEAPKM_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer (make test-sanitize); the allocation-probe tests are left out" OFF)
option(SEAPKM_UNITY_BUILD "Compile the library and the Python module as a few unity batches (the package build: each unit's share of Eigen and of the model headers is compiled once per batch, about 40 % less CPU); per-file units when OFF (incremental development builds)" OFF)
option(SEAPKM_NATIVE "Compile for the build machine's CPU (-march=native: AVX2/FMA where present); the binaries then run only on such CPUs" OFF)

# Eigen and yaml-cpp: system or user-given installations, else those of PyPI cmeel-eigen and
# cmeel-yaml-cpp in the running Python environment (so `pip install .` needs nothing else).
find_package(Eigen3 3.3 CONFIG QUIET)
find_package(yaml-cpp 0.6 CONFIG QUIET)
if(NOT Eigen3_FOUND OR NOT yaml-cpp_FOUND)
  find_package(Python 3.9 COMPONENTS Interpreter REQUIRED)
  execute_process(
    COMMAND "${Python_EXECUTABLE}" -c
            "import os, sys; print(';'.join(os.path.join(p, 'cmeel.prefix') for p in sys.path if os.path.isdir(os.path.join(p, 'cmeel.prefix'))))"
    OUTPUT_VARIABLE SEAPKM_CMEEL_PREFIX OUTPUT_STRIP_TRAILING_WHITESPACE)
  list(APPEND CMAKE_PREFIX_PATH ${SEAPKM_CMEEL_PREFIX})
  find_package(Eigen3 3.3 CONFIG REQUIRED)
  find_package(yaml-cpp 0.6 CONFIG REQUIRED)
endif()
# the model file reader (cpp/src/model_yaml.cpp); yaml-cpp 0.8 names its target yaml-cpp::yaml-cpp
if(TARGET yaml-cpp::yaml-cpp)
  set(SEAPKM_YAML_CPP yaml-cpp::yaml-cpp)
else()
  set(SEAPKM_YAML_CPP yaml-cpp)
endif()

if(SEAPKM_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer -g)
  add_link_options(-fsanitize=address,undefined)
endif()

# ---- fuzzing and ThreadSanitizer (make fuzz, make test-sanitize; docs/reliability.md) ----
option(SEAPKM_FUZZ "Build the libFuzzer targets of tests/fuzz (clang only; the library with fuzzer-no-link, ASan, UBSan)" OFF)
option(SEAPKM_SANITIZE_THREAD "Build with ThreadSanitizer (make test-sanitize, build/tsan)" OFF)
if(SEAPKM_FUZZ)
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer -g)
  add_link_options(-fsanitize=address,undefined)
  add_subdirectory(tests/fuzz)
endif()
if(SEAPKM_SANITIZE_THREAD)
  add_compile_options(-fsanitize=thread -fno-omit-frame-pointer -g)
  add_link_options(-fsanitize=thread)
endif()
# ---- end fuzzing and ThreadSanitizer ----

add_library(seapkm STATIC
  cpp/src/chain_model.cpp
  cpp/src/forward_kinematics.cpp
  cpp/src/twist_derivatives.cpp
  cpp/src/jacobian_derivatives.cpp
  cpp/src/inverse_dynamics_dt.cpp
  cpp/src/pkm_model.cpp
  cpp/src/pkm_topology.cpp
  cpp/src/platform_motion.cpp
  cpp/src/ups_inverse_kinematics.cpp
  cpp/src/limb_inverse_kinematics.cpp
  cpp/src/actuator_forces.cpp
  cpp/src/sea_feedforward.cpp
  cpp/src/task_forward_dynamics.cpp
  cpp/src/sea_simulator.cpp
  cpp/src/text_format.cpp
  cpp/src/format_g17.cpp
  cpp/src/model_yaml.cpp
  cpp/src/ups_lanes.cpp
  cpp/src/ups_lanes_generic.cpp
  cpp/src/chain_lanes.cpp
  cpp/src/chain_position_ik.cpp
  cpp/src/chain_lanes_generic.cpp)
add_library(seapkm::seapkm ALIAS seapkm)
# the U-P-S lane kernels, one unit per instruction set, chosen at run time (cpp/src/ups_lanes.hpp)
if(CMAKE_SYSTEM_PROCESSOR MATCHES "x86_64|AMD64|amd64" AND CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
  target_sources(seapkm PRIVATE cpp/src/ups_lanes_avx2.cpp cpp/src/ups_lanes_avx512.cpp)
  # the general-limb lane kernels likewise (cpp/src/chain_lanes.hpp)
  target_sources(seapkm PRIVATE cpp/src/chain_lanes_avx2.cpp cpp/src/chain_lanes_avx512.cpp)
  set_source_files_properties(cpp/src/chain_lanes_avx2.cpp PROPERTIES COMPILE_OPTIONS "-mavx2;-mfma")
  set_source_files_properties(cpp/src/chain_lanes_avx512.cpp PROPERTIES COMPILE_OPTIONS "-mavx512f;-mavx2;-mfma")
  set_source_files_properties(cpp/src/chain_lanes.cpp PROPERTIES COMPILE_DEFINITIONS SEAPKM_LANES_X86)
  set_source_files_properties(cpp/src/ups_lanes_avx2.cpp PROPERTIES COMPILE_OPTIONS "-mavx2;-mfma")
  set_source_files_properties(cpp/src/ups_lanes_avx512.cpp PROPERTIES COMPILE_OPTIONS "-mavx512f;-mavx2;-mfma")
  set_source_files_properties(cpp/src/ups_lanes.cpp PROPERTIES COMPILE_DEFINITIONS SEAPKM_LANES_X86)
endif()
# the kernel units define their own vector helpers: never batched with the other units
set_source_files_properties(cpp/src/chain_lanes_generic.cpp PROPERTIES SKIP_UNITY_BUILD_INCLUSION ON)
target_include_directories(seapkm PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/cpp/include>
  $<INSTALL_INTERFACE:include>)
target_link_libraries(seapkm PUBLIC Eigen3::Eigen PRIVATE ${SEAPKM_YAML_CPP})
target_compile_features(seapkm PUBLIC cxx_std_17)
if(SEAPKM_UNITY_BUILD)
  # two batches for two cores; the lane kernels have per-file options and stay separate units
  set_target_properties(seapkm PROPERTIES UNITY_BUILD ON UNITY_BUILD_BATCH_SIZE 9)
endif()
if(CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
  target_compile_options(seapkm PRIVATE -Wall -Wextra)
  # PUBLIC: Eigen's alignment of fixed-size members depends on the instruction set, so every
  # translation unit sharing PkmData must be compiled with the same -march
  if(SEAPKM_NATIVE)
    target_compile_options(seapkm PUBLIC -march=native)
  endif()
endif()

if(SEAPKM_BUILD_PYTHON)
  find_package(Python 3.9 COMPONENTS Interpreter Development.Module REQUIRED)
  execute_process(COMMAND "${Python_EXECUTABLE}" -m nanobind --cmake_dir
                  OUTPUT_VARIABLE nanobind_ROOT OUTPUT_STRIP_TRAILING_WHITESPACE)
  find_package(nanobind CONFIG REQUIRED)
  nanobind_add_module(_core NB_STATIC
    python/bindings/module.cpp
    python/bindings/chain_bindings.cpp
    python/bindings/pkm_bindings.cpp
    python/bindings/sim_bindings.cpp
    python/bindings/csv_bindings.cpp
    python/bindings/text_bindings.cpp)  # the text readers, for tests/fuzz
  target_link_libraries(_core PRIVATE seapkm)
  if(SEAPKM_UNITY_BUILD)
    set_target_properties(_core PROPERTIES UNITY_BUILD ON UNITY_BUILD_BATCH_SIZE 3)
  endif()
  # cmeel-yaml-cpp's shared library, installed beside the package (site-packages/cmeel.prefix/lib)
  set_target_properties(_core PROPERTIES INSTALL_RPATH "$ORIGIN/../cmeel.prefix/lib")
  install(TARGETS _core LIBRARY DESTINATION seapkm)
  # the examples ship with the package (seapkm demo, seapkm examples copy DIR) from any folder
  install(DIRECTORY examples/models examples/trajectories examples/urdf DESTINATION seapkm/examples
          FILES_MATCHING PATTERN "*.yaml" PATTERN "*.csv" PATTERN "*.urdf")
endif()

if(SEAPKM_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests/cpp)
  # the control-loop tests replace the global operator new: their own executable
  if(NOT SEAPKM_SANITIZE)
    find_package(GTest REQUIRED)
    include(GoogleTest)
    add_executable(seapkm_control_loop_tests tests/cpp/test_control_loop.cpp)
    target_compile_definitions(seapkm_control_loop_tests PRIVATE SEAPKM_CONTROL_LOOP_TESTS)
    target_link_libraries(seapkm_control_loop_tests PRIVATE seapkm GTest::gtest GTest::gtest_main)
    gtest_discover_tests(seapkm_control_loop_tests DISCOVERY_TIMEOUT 60)
  endif()
endif()

if(SEAPKM_BUILD_BENCHMARKS)
  add_subdirectory(benchmarks)
endif()

# CMake package: find_package(seapkm CONFIG) -> seapkm::seapkm
if(NOT SEAPKM_BUILD_PYTHON)
  include(GNUInstallDirs)
  include(CMakePackageConfigHelpers)
  install(TARGETS seapkm EXPORT seapkmTargets ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
  install(DIRECTORY cpp/include/seapkm DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
  install(EXPORT seapkmTargets NAMESPACE seapkm:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/seapkm)
  configure_package_config_file(cmake/seapkmConfig.cmake.in ${CMAKE_CURRENT_BINARY_DIR}/seapkmConfig.cmake
                                INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/seapkm)
  write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/seapkmConfigVersion.cmake
                                   COMPATIBILITY SameMajorVersion)
  install(FILES ${CMAKE_CURRENT_BINARY_DIR}/seapkmConfig.cmake ${CMAKE_CURRENT_BINARY_DIR}/seapkmConfigVersion.cmake
          DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/seapkm)
endif()
