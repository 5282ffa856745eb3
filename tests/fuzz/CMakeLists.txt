# libFuzzer targets (configure with CXX=clang++ -DNMSH_FUZZ=ON; -DNMSH_DECODER_ONLY=ON
# avoids the encoder's dependencies). The decoder sources are compiled again here with
# coverage instrumentation. Run, e.g.:
#   ./fuzz_decode -max_len=4096 -timeout=10 WORK_DIR ${PROJECT_SOURCE_DIR}/tests/fuzz/corpus
# The corpus is replayed as an ordinary ctest by tests/format/test_fuzz_replay.cpp.
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "NMSH_FUZZ needs clang (libFuzzer): configure with CXX=clang++")
endif()

file(GLOB nmsh_fuzz_decoder_srcs CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/format/*.cpp)
add_library(nmsh_decoder_fuzz STATIC ${nmsh_fuzz_decoder_srcs})
target_include_directories(nmsh_decoder_fuzz PUBLIC ${PROJECT_SOURCE_DIR})
target_compile_options(nmsh_decoder_fuzz PUBLIC -fsanitize=fuzzer-no-link,address,undefined -g)
target_link_options(nmsh_decoder_fuzz PUBLIC -fsanitize=address,undefined)

add_executable(fuzz_decode ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_decode.cpp)
target_link_libraries(fuzz_decode PRIVATE nmsh_decoder_fuzz)
target_compile_options(fuzz_decode PRIVATE -fsanitize=fuzzer,address,undefined -g)
target_link_options(fuzz_decode PRIVATE -fsanitize=fuzzer,address,undefined)

# One target per mesh reader (issue 12): the same harness, the format fixed at compile
# time. Seeds in corpus/<format>/, e.g.
#   nice ./fuzz_read_ply -jobs=1 -runs=1000000 -max_len=4096 WORK_DIR ${PROJECT_SOURCE_DIR}/tests/fuzz/corpus/ply
file(GLOB nmsh_fuzz_common_srcs CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/common/*.cpp)
add_library(nmsh_common_fuzz STATIC ${nmsh_fuzz_common_srcs})
target_include_directories(nmsh_common_fuzz PUBLIC ${PROJECT_SOURCE_DIR})
target_compile_options(nmsh_common_fuzz PUBLIC -fsanitize=fuzzer-no-link,address,undefined -g)
target_link_options(nmsh_common_fuzz PUBLIC -fsanitize=address,undefined)
foreach(format Ply Obj Off Stl)
  string(TOLOWER ${format} lower)
  add_executable(fuzz_read_${lower} ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_read_mesh.cpp)
  target_compile_definitions(fuzz_read_${lower} PRIVATE NMSH_FUZZ_FORMAT=${format})
  target_link_libraries(fuzz_read_${lower} PRIVATE nmsh_common_fuzz)
  target_compile_options(fuzz_read_${lower} PRIVATE -fsanitize=fuzzer,address,undefined -g)
  target_link_options(fuzz_read_${lower} PRIVATE -fsanitize=fuzzer,address,undefined)
endforeach()
