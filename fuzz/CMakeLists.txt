# libFuzzer targets for topex's input adapters: MAVLink frames off the wire, signed frames, the
# YAML config, VLP-16 packets and their assembly, registered-scan datagrams and their
# reassembly, and world files (meshes, point clouds, OctoMap maps). A project of its own,
# configured with clang, so the normal gcc build never sees it (bench/fuzz.sh configures, builds
# and runs it):
#   cmake -S fuzz -B build-fuzz -DCMAKE_CXX_COMPILER=clang++ -DCMAKE_C_COMPILER=clang
#   cmake --build build-fuzz
# It compiles the few sources each target needs straight from ../src, instrumented, rather than
# the whole topex tree.
cmake_minimum_required(VERSION 3.22)
# C as well: PCL's VTK dependency probes MPI with a C compiler at configure time.
project(topex_fuzz LANGUAGES C CXX)

if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "fuzz/ needs clang for libFuzzer: configure with -DCMAKE_CXX_COMPILER=clang++")
endif()
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "Build type" FORCE)
endif()

get_filename_component(TOPEX_ROOT "${CMAKE_CURRENT_SOURCE_DIR}/.." ABSOLUTE)

find_package(OpenSSL REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(assimp REQUIRED)
find_package(octomap REQUIRED)
# Only PCL's io: the PCD reader is the part under test.
find_package(PCL 1.12 REQUIRED COMPONENTS common io)

# Code under test gets coverage feedback and the sanitizers; the fuzzer's main() is linked only
# into the executables. UB aborts, so libFuzzer keeps it as a crash rather than a log line.
set(TOPEX_FUZZ_SANITIZERS address,undefined)
set(TOPEX_FUZZ_COMPILE_FLAGS -fsanitize=fuzzer-no-link,${TOPEX_FUZZ_SANITIZERS}
  -fno-sanitize-recover=undefined -fno-omit-frame-pointer -g)

function(topex_fuzz_library name)
  cmake_parse_arguments(ARG "EIGEN_UNCOVERED" "" "SOURCES;DEPS" ${ARGN})
  list(TRANSFORM ARG_SOURCES PREPEND "${TOPEX_ROOT}/src/")
  add_library(${name} STATIC ${ARG_SOURCES})
  target_include_directories(${name} PUBLIC "${TOPEX_ROOT}/include" "${TOPEX_ROOT}/rt/include")
  target_compile_options(${name} PRIVATE ${TOPEX_FUZZ_COMPILE_FLAGS} -Wall -Wextra)
  target_link_libraries(${name} PUBLIC ${ARG_DEPS})
  if(ARG_EIGEN_UNCOVERED)
    target_compile_options(${name} PRIVATE
      -fsanitize-coverage-ignorelist=${CMAKE_CURRENT_SOURCE_DIR}/coverage_ignore.txt)
  endif()
endfunction()

function(topex_fuzzer name source)
  add_executable(${name} ${source})
  target_compile_options(${name} PRIVATE
    -fsanitize=fuzzer,${TOPEX_FUZZ_SANITIZERS} -fno-sanitize-recover=undefined
    -fno-omit-frame-pointer -g -Wall -Wextra)
  target_link_options(${name} PRIVATE -fsanitize=fuzzer,${TOPEX_FUZZ_SANITIZERS})
  target_link_libraries(${name} PRIVATE ${ARGN})
endfunction()

topex_fuzz_library(topex_fuzz_mavlink
  SOURCES mavlink/frame.cpp mavlink/messages.cpp mavlink/signing.cpp
  DEPS OpenSSL::Crypto)
# The core's config loader and the daemon's section loader (endpoint.cpp: its HOST:PORT check).
topex_fuzz_library(topex_fuzz_config
  SOURCES config/config_loader.cpp daemon/daemon_config.cpp fc/endpoint.cpp
  DEPS yaml-cpp Eigen3::Eigen)

topex_fuzzer(fuzz_mavlink_frame mavlink_frame.cpp topex_fuzz_mavlink)
topex_fuzzer(fuzz_mavlink_signing mavlink_signing.cpp topex_fuzz_mavlink)
topex_fuzzer(fuzz_config config.cpp topex_fuzz_config)
# The sensor edges: pure code over bytes, the whole of src/sensors.
topex_fuzz_library(topex_fuzz_sensors EIGEN_UNCOVERED
  SOURCES sensors/vlp16_packet.cpp sensors/vlp16_assembler.cpp sensors/scan_protocol.cpp
    sensors/scan_reassembler.cpp
  DEPS Eigen3::Eigen)
# The world-file loader with the grid it fills; Assimp, PCL and OctoMap are the Debian builds,
# uninstrumented, so coverage guides through our code and the sanitizers watch our side.
topex_fuzz_library(topex_fuzz_worlds EIGEN_UNCOVERED
  SOURCES worlds/world_file.cpp worlds/world_sources.cpp worlds/file_headers.cpp worlds/voxelize.cpp
    sim/voxel_world.cpp
  DEPS Eigen3::Eigen assimp::assimp ${PCL_LIBRARIES} ${OCTOMAP_LIBRARIES})
target_include_directories(topex_fuzz_worlds SYSTEM PUBLIC ${PCL_INCLUDE_DIRS} ${OCTOMAP_INCLUDE_DIRS})
target_compile_definitions(topex_fuzz_worlds PUBLIC ${PCL_DEFINITIONS})

topex_fuzzer(fuzz_vlp16 vlp16.cpp topex_fuzz_sensors)
topex_fuzzer(fuzz_scan_chunks scan_chunks.cpp topex_fuzz_sensors)
foreach(format mesh pcd octomap)
  topex_fuzzer(fuzz_world_${format} world_file.cpp topex_fuzz_worlds)
endforeach()
foreach(target fuzz_vlp16 fuzz_scan_chunks fuzz_world_mesh fuzz_world_pcd fuzz_world_octomap)
  target_compile_options(${target} PRIVATE
    -fsanitize-coverage-ignorelist=${CMAKE_CURRENT_SOURCE_DIR}/coverage_ignore.txt)
endforeach()
target_compile_definitions(fuzz_world_mesh PRIVATE TOPEX_FUZZ_WORLD_FORMAT=1)
target_compile_definitions(fuzz_world_pcd PRIVATE TOPEX_FUZZ_WORLD_FORMAT=2)
target_compile_definitions(fuzz_world_octomap PRIVATE TOPEX_FUZZ_WORLD_FORMAT=3)

# Writes the committed seeds of the targets above (fuzz/seeds.cpp); not a fuzzer.
add_executable(fuzz_seed_writer seeds.cpp)
target_compile_options(fuzz_seed_writer PRIVATE -fsanitize=${TOPEX_FUZZ_SANITIZERS} -Wall -Wextra)
target_link_options(fuzz_seed_writer PRIVATE -fsanitize=${TOPEX_FUZZ_SANITIZERS})
target_include_directories(fuzz_seed_writer SYSTEM PRIVATE ${OCTOMAP_INCLUDE_DIRS})
target_link_libraries(fuzz_seed_writer PRIVATE topex_fuzz_sensors ${OCTOMAP_LIBRARIES})
