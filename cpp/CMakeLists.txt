# The C++ core: one static library, one source folder per layer (the simulation's effects and
# sensors each in their own file, picked up here without a list).
file(GLOB SPIDAR_CORE_SOURCES CONFIGURE_DEPENDS
  ${CMAKE_CURRENT_SOURCE_DIR}/src/model/*.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/terrain/*.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/allocation/*.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/control/*.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/gait/*.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/mission/*.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/loop/*.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/sim/*.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/sim/effects/*.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/sim/sensors/*.cpp)

find_package(Threads REQUIRED)  # the batch of environments' thread pool (loop/thread_pool.hpp)
# The ProxQP solver compiles alone: its headers make it the slowest source by far.
spidar_batched_sources(SPIDAR_CORE_BATCHES NAME core BATCH 8 SOURCES ${SPIDAR_CORE_SOURCES}
  ALONE ${CMAKE_CURRENT_SOURCE_DIR}/src/allocation/proxqp_solver.cpp)
add_library(spidar_core STATIC ${SPIDAR_CORE_BATCHES})
add_library(spidar::core ALIAS spidar_core)
set_target_properties(spidar_core PROPERTIES POSITION_INDEPENDENT_CODE ON)
target_include_directories(spidar_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_compile_options(spidar_core PRIVATE -Wall -Wextra)
if(SPIDAR_UNITY_BUILD)
  # A source's anonymous-namespace type held by its class's Impl is fine in its own translation
  # unit; included into a batch, GCC takes the source for a header and warns.
  target_compile_options(spidar_core PRIVATE -Wno-subobject-linkage)
endif()
target_link_libraries(spidar_core
  PUBLIC Eigen3::Eigen Threads::Threads
  PRIVATE urdfdom::urdfdom_model ${SPIDAR_TINYXML2_TARGET} ${SPIDAR_NLOPT_TARGET} PkgConfig::BULLET)
include(${PROJECT_SOURCE_DIR}/cmake/proxsuite.cmake)  # ProxQP headers for the allocation QP
