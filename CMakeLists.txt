cmake_minimum_required(VERSION 3.20)
project(nmsh VERSION 0.1.0 LANGUAGES CXX)

# Release by default: the codec is numeric and its tests run real meshes.
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)

option(NMSH_BUILD_TESTS "Build the test suite" ON)
option(NMSH_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(NMSH_FUZZ "Build libFuzzer targets (needs clang)" OFF)
option(NMSH_DECODER_ONLY "Build only the dependency-free decoder library and nmdec" OFF)

add_compile_options(-Wall -Wextra)
# The reconstruction arithmetic is normative (spec/nmsh-format.md): encoder and decoder
# must agree bit for bit, so no fused multiply-add contraction anywhere.
add_compile_options(-ffp-contract=off)

if(NMSH_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

# One static library per pipeline folder; a folder without sources yet is an
# INTERFACE library so the graph is the same from the first commit on.
function(nmsh_module name dir)
  file(GLOB srcs CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/${dir}/*.cpp)
  if(srcs)
    add_library(${name} STATIC ${srcs})
    target_link_libraries(${name} PUBLIC ${ARGN})
    target_include_directories(${name} PUBLIC ${PROJECT_SOURCE_DIR})
  else()
    add_library(${name} INTERFACE)
    target_link_libraries(${name} INTERFACE ${ARGN})
    target_include_directories(${name} INTERFACE ${PROJECT_SOURCE_DIR})
  endif()
endfunction()

function(nmsh_tool name)
  if(EXISTS ${PROJECT_SOURCE_DIR}/tools/${name}.cpp)
    add_executable(${name} ${PROJECT_SOURCE_DIR}/tools/${name}.cpp)
    target_link_libraries(${name} PRIVATE ${ARGN})
  endif()
endfunction()

# common/: geometry types, mesh file IO, checksums. No third-party dependencies.
nmsh_module(nmsh_common common)
# format/: the .nmsh bitstream, entropy decoding, normative reconstruction, streaming
# decoder. Depends on nmsh_common only: no OpenMesh, Eigen or Draco.
nmsh_module(nmsh_decoder format nmsh_common)
find_package(Threads REQUIRED)  # format/decode_helper.cpp: NmshStreamDecoder::set_threads(2)
target_link_libraries(nmsh_decoder PUBLIC Threads::Threads)
# Usage requirements of the normative arithmetic (its sources also pin it themselves,
# common/strict_fp.h): whoever builds against the decoder gets no contraction and, on
# 32-bit x86, SSE2 doubles instead of x87 excess precision.
target_compile_options(nmsh_decoder PUBLIC -ffp-contract=off)
if(CMAKE_SYSTEM_PROCESSOR MATCHES "^(i.86|x86)$" OR (CMAKE_SYSTEM_PROCESSOR MATCHES "x86_64|AMD64" AND CMAKE_SIZEOF_VOID_P EQUAL 4))
  target_compile_options(nmsh_decoder PUBLIC -msse2 -mfpmath=sse)
endif()
nmsh_tool(nmdec nmsh_decoder)

if(NOT NMSH_DECODER_ONLY)
  find_package(Eigen3 REQUIRED NO_MODULE)
  find_package(draco REQUIRED)
  find_package(Threads REQUIRED)
  find_package(TBB REQUIRED)  # common/parallel.h: the one task pool

  # codec/: the encoder side, one library per stage.
  nmsh_module(nmsh_mesh codec/mesh nmsh_common)                    # validation, repair, topology, generators
  nmsh_module(nmsh_geometry codec/geometry nmsh_common TBB::tbb Threads::Threads)  # BVH, sampling, Metro distance
  nmsh_module(nmsh_param codec/param nmsh_mesh nmsh_geometry nmsh_decoder Eigen3::Eigen)  # MAPS
  nmsh_module(nmsh_remesh codec/remesh nmsh_param nmsh_decoder Eigen3::Eigen)  # INM / VNM / VVM (Eigen: sparse solves)
  nmsh_module(nmsh_encode codec/encode nmsh_remesh nmsh_decoder)  # quantize, entropy code
  nmsh_module(nmsh_baseline codec/baseline nmsh_geometry draco::draco)  # Draco, the comparison baseline
  add_library(nmsh_codec INTERFACE)
  target_link_libraries(nmsh_codec INTERFACE nmsh_encode nmsh_remesh nmsh_param nmsh_geometry nmsh_mesh nmsh_decoder)

  nmsh_tool(nmdist nmsh_geometry)
  nmsh_tool(nmparam nmsh_param)
  nmsh_tool(nmremesh nmsh_codec)
  nmsh_tool(nmenc nmsh_codec)
  nmsh_tool(nmdemo nmsh_codec nmsh_baseline)
  nmsh_tool(nmbench nmsh_codec nmsh_baseline)

  if(NMSH_BUILD_TESTS)
    enable_testing()
    add_subdirectory(tests)
  endif()
endif()

if(NMSH_FUZZ)
  add_subdirectory(tests/fuzz)
endif()
