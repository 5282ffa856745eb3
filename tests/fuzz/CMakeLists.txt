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
