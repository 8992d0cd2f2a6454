find_package(GTest REQUIRED)
find_package(Threads REQUIRED)
include(GoogleTest)

file(GLOB SEAPKM_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp)
add_executable(seapkm_tests ${SEAPKM_TEST_SOURCES})
target_link_libraries(seapkm_tests PRIVATE seapkm GTest::gtest GTest::gtest_main Threads::Threads)
gtest_discover_tests(seapkm_tests DISCOVERY_TIMEOUT 60)
