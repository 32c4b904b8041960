file(GLOB SPIDAR_BINDING_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
# No link-time optimisation (pybind11 adds -flto unless this is defined): it would reach only the
# thin binding sources (the core is an ordinary static library), and with it the objects hold
# only compiler IR, so every link, even a reinstall that recompiles nothing, optimises all of them
# again (minutes).
set(CMAKE_INTERPROCEDURAL_OPTIMIZATION OFF)
# Two batches: pybind11's headers cost a third of each source's compile time.
spidar_batched_sources(SPIDAR_BINDING_BATCHES NAME bindings BATCH 4 SOURCES ${SPIDAR_BINDING_SOURCES})
pybind11_add_module(_core MODULE ${SPIDAR_BINDING_BATCHES})
target_link_libraries(_core PRIVATE spidar::core)
install(TARGETS _core LIBRARY DESTINATION .)
