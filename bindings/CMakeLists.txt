# layerscan._core: type translation between numpy/Python and layerscan::core, nothing more.
find_package(Python REQUIRED COMPONENTS Interpreter Development.Module)
find_package(pybind11 CONFIG REQUIRED)

pybind11_add_module(_core MODULE
  module.cpp
  arrays.cpp
  bind_config.cpp
  bind_description.cpp
  bind_extractor.cpp
  bind_sim.cpp
  bind_frames.cpp
  bind_floor.cpp
  bind_io.cpp
  bind_oni.cpp)
target_link_libraries(_core PRIVATE layerscan::core layerscan::sim layerscan::io)
if(LAYERSCAN_WITH_OPENNI2)
  target_sources(_core PRIVATE bind_grabber.cpp)
  target_link_libraries(_core PRIVATE layerscan::openni2)
else()  # the grabber's stand-in says it was left out
  target_sources(_core PRIVATE bind_grabber_unavailable.cpp)
endif()
layerscan_set_warnings(_core)
install(TARGETS _core LIBRARY DESTINATION layerscan COMPONENT python)
