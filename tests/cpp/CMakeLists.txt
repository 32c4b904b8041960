find_package(GTest REQUIRED)
include(GoogleTest)

file(GLOB SPIDAR_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp)
spidar_batched_sources(SPIDAR_TEST_BATCHES NAME tests BATCH 8 SOURCES ${SPIDAR_TEST_SOURCES})
add_executable(spidar_tests ${SPIDAR_TEST_BATCHES})
target_link_libraries(spidar_tests PRIVATE spidar::core GTest::gtest GTest::gtest_main)
target_compile_definitions(spidar_tests PRIVATE SPIDAR_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
gtest_discover_tests(spidar_tests DISCOVERY_TIMEOUT 60)
