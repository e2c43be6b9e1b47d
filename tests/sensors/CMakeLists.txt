# The sensors edges, tested on bytes built by hand from the formats and on synthetic rotations.
foreach(name vlp16_packet vlp16_assembler scan_protocol clock_offset)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/test_${name}.cpp)
    topex_add_test(test_sensors_${name} SOURCES test_${name}.cpp DEPS topex_sensors)
  endif()
endforeach()

# Its own executable: the allocation counter replaces operator new for everything linked with it.
if(TARGET topex_rt_alloc_counter)
  topex_add_test(test_sensors_hot_path_alloc SOURCES test_hot_path_alloc.cpp
    DEPS topex_sensors topex_rt_alloc_counter)
endif()
