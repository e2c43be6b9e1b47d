# Modules depend downward only: geometry <- mapping <- frontier <- graph <- planning; sim beside;
# worlds (file loaders) on sim; peers and oracle (benchmark planners) beside planning; mission
# (lock-step runs) and config above them; the app on top.
add_subdirectory(geometry)
add_subdirectory(mapping)
add_subdirectory(frontier)
add_subdirectory(graph)
add_subdirectory(planning)
add_subdirectory(sim)
add_subdirectory(worlds)
add_subdirectory(peers)
add_subdirectory(oracle)
add_subdirectory(mission)
add_subdirectory(config)
# The daemon's edges and pipeline: the MAVLink codec, the flight-controller link over UDP, and
# the threaded pipeline that wires the core in real time.
foreach(module mavlink sensors fc hil pipeline daemon)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${module}/CMakeLists.txt)
    add_subdirectory(${module})
  endif()
endforeach()
add_subdirectory(app)
