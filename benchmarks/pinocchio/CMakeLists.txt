# Pinocchio baseline of benchmarks/run.py, a separate small project (the main build and `make test`
# do not depend on Pinocchio). Configure with the `pin` wheel's prefix:
#   cmake -S benchmarks/pinocchio -B build/bench-pin -DCMAKE_BUILD_TYPE=Release \
#         -DCMAKE_PREFIX_PATH=<site-packages>/cmeel.prefix
# It builds the seapkm library from this checkout (its own copy, in this build tree).
cmake_minimum_required(VERSION 3.18)
project(seapkm_bench_pinocchio LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
# header-only: Pinocchio's templates compiled here with the same compiler and flags as seapkm
# (OFF: call the wheel's precompiled instantiations in libpinocchio_default)
option(SEAPKM_PIN_HEADER_ONLY "Use Pinocchio header-only" ON)

# the pin wheel's Pinocchio config asks for urdfdom_headers, whose CMake config the wheels do not
# ship (only the URDF parser needs it, not used here): an empty stand-in if it is missing
find_package(urdfdom_headers CONFIG QUIET)
if(NOT urdfdom_headers_FOUND)
  set(_stub ${CMAKE_CURRENT_BINARY_DIR}/urdfdom_headers_stub)
  file(WRITE ${_stub}/urdfdom_headersConfig.cmake
       "if(NOT TARGET urdfdom_headers::urdfdom_headers)\n  add_library(urdfdom_headers::urdfdom_headers INTERFACE IMPORTED)\nendif()\n")
  set(urdfdom_headers_DIR ${_stub} CACHE PATH "stand-in config" FORCE)
endif()
find_package(pinocchio CONFIG REQUIRED)
add_subdirectory(${CMAKE_CURRENT_SOURCE_DIR}/../.. seapkm EXCLUDE_FROM_ALL)

add_executable(seapkm_bench_pinocchio bench_pinocchio.cpp)
if(SEAPKM_PIN_HEADER_ONLY)
  target_link_libraries(seapkm_bench_pinocchio PRIVATE seapkm pinocchio::pinocchio_headers)
else()
  target_link_libraries(seapkm_bench_pinocchio PRIVATE seapkm pinocchio::pinocchio_default)
endif()
