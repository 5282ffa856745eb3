find_package(doctest REQUIRED)

add_library(nmsh_test_main OBJECT doctest_main.cpp)
target_link_libraries(nmsh_test_main PUBLIC doctest::doctest)

# tests/<module>/test_<what>.cpp becomes one executable linked to nmsh_<module>
# (format/ tests link only the decoder: they prove it stands alone; round trips live in encode/).
set(NMSH_TEST_LIBS_common nmsh_common)
set(NMSH_TEST_LIBS_format nmsh_decoder)
set(NMSH_TEST_LIBS_mesh nmsh_mesh)
set(NMSH_TEST_LIBS_geometry nmsh_geometry nmsh_mesh)
set(NMSH_TEST_LIBS_param nmsh_param)
set(NMSH_TEST_LIBS_remesh nmsh_remesh)
set(NMSH_TEST_LIBS_encode nmsh_codec)

# Test cases named "... shared corpus ..." read the real meshes in ../shared/corpus. A
# checkout without them (a fresh CI machine) leaves those cases out, and says so here:
# every test that CI runs needs only the project's own corpus/.
set(NMSH_SHARED_CORPUS "${PROJECT_SOURCE_DIR}/../shared/corpus")
set(NMSH_TEST_ARGS)
if(NOT EXISTS "${NMSH_SHARED_CORPUS}/horse.ply")
  message(WARNING "nmsh: ${NMSH_SHARED_CORPUS} is absent: the test cases on the shared corpus are left out")
  set(NMSH_TEST_ARGS "--test-case-exclude=*shared corpus*")
endif()

foreach(module common format mesh geometry param remesh encode)
  file(GLOB srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${module}/test_*.cpp)
  foreach(test_src ${srcs})
    get_filename_component(test ${test_src} NAME_WE)
    add_executable(${test} ${test_src} $<TARGET_OBJECTS:nmsh_test_main>)
    target_link_libraries(${test} PRIVATE ${NMSH_TEST_LIBS_${module}} doctest::doctest)
    target_compile_definitions(${test} PRIVATE
      NMSH_CORPUS_DIR="${PROJECT_SOURCE_DIR}/corpus"
      NMSH_SHARED_CORPUS_DIR="${NMSH_SHARED_CORPUS}")
    add_test(NAME ${module}.${test} COMMAND ${test} ${NMSH_TEST_ARGS} WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
  endforeach()
endforeach()

# zstd is a test-only dependency: the entropy test compares the range coder against it.
find_package(zstd REQUIRED)
target_link_libraries(test_stream_entropy PRIVATE zstd::libzstd_shared)

# Shell-level tests of the CLIs (exit codes, one-line errors): tests/cli/*.sh <build> <src>
file(GLOB NMSH_CLI_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cli/*.sh)
foreach(cli_test ${NMSH_CLI_TESTS})
  get_filename_component(name ${cli_test} NAME_WE)
  add_test(NAME cli.${name} COMMAND bash ${cli_test} ${PROJECT_BINARY_DIR} ${PROJECT_SOURCE_DIR})
endforeach()

# format/ + common/ built outside CMake the way a vendor would (-O3 -march=native
# -std=gnu++20, contracting), with GCC and, if installed, clang: golden hashes and real
# streams must still decode bit-exactly (tests/vendored/vendored_build.sh).
foreach(cxx g++ clang++)
  find_program(NMSH_VENDORED_${cxx} ${cxx})
  if(NMSH_VENDORED_${cxx})
    add_test(NAME format.vendored_${cxx} COMMAND bash ${PROJECT_SOURCE_DIR}/tests/vendored/vendored_build.sh
             ${NMSH_VENDORED_${cxx}} ${CMAKE_CURRENT_BINARY_DIR}/vendored-${cxx} ${PROJECT_SOURCE_DIR} ${PROJECT_BINARY_DIR})
  elseif(cxx STREQUAL "g++")
    message(FATAL_ERROR "g++ not found: the vendored-build test needs it")
  endif()
endforeach()
