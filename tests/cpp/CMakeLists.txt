find_package(GTest REQUIRED)
find_package(Threads REQUIRED)
include(GoogleTest)

# The zero-allocation tests interpose malloc/free and operator new: their own executable, so the
# other tests keep the real allocator (and AddressSanitizer's, in the sanitizer build).
# A file is a probe test when it replaces the allocator (grep "operator new" to find them).
file(GLOB SEAPKM_PROBE_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_zero_allocation.cpp
     ${CMAKE_CURRENT_SOURCE_DIR}/test_sea_simulator.cpp)
file(GLOB SEAPKM_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp)
list(REMOVE_ITEM SEAPKM_TEST_SOURCES ${SEAPKM_PROBE_TESTS})
add_executable(seapkm_tests ${SEAPKM_TEST_SOURCES})
target_link_libraries(seapkm_tests PRIVATE seapkm GTest::gtest GTest::gtest_main Threads::Threads)
gtest_discover_tests(seapkm_tests DISCOVERY_TIMEOUT 60)

# (nor under ThreadSanitizer, which cannot run with an interposed malloc)
if(NOT SEAPKM_SANITIZE AND NOT SEAPKM_SANITIZE_THREAD)
  add_executable(seapkm_zero_allocation_tests ${SEAPKM_PROBE_TESTS})
  target_link_libraries(seapkm_zero_allocation_tests PRIVATE seapkm GTest::gtest GTest::gtest_main Threads::Threads)
  gtest_discover_tests(seapkm_zero_allocation_tests DISCOVERY_TIMEOUT 60)
endif()
# the model-file tests read the shipped examples/models
target_compile_definitions(seapkm_tests PRIVATE SEAPKM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# test_format_g17.cpp (in seapkm_tests through the glob above) once more against the portable
# digit path of cpp/src/format_g17.cpp, the one builds without SSE2 take
add_executable(seapkm_format_g17_scalar_tests ${CMAKE_CURRENT_SOURCE_DIR}/test_format_g17.cpp
               ${PROJECT_SOURCE_DIR}/cpp/src/format_g17.cpp)
target_compile_definitions(seapkm_format_g17_scalar_tests PRIVATE SEAPKM_FORMAT_G17_SCALAR)
target_include_directories(seapkm_format_g17_scalar_tests PRIVATE ${PROJECT_SOURCE_DIR}/cpp/include)
target_link_libraries(seapkm_format_g17_scalar_tests PRIVATE GTest::gtest GTest::gtest_main)
gtest_discover_tests(seapkm_format_g17_scalar_tests TEST_PREFIX scalar. DISCOVERY_TIMEOUT 60)
