# libFuzzer target for the language front end: fuzz_parse (docs/fuzzing.md).
# Configure a separate build with clang:
#   CC=clang CXX=clang++ cmake -S . -B build-fuzz -G Ninja -DSTRATA_FUZZ=ON -DSTRATA_BENCH=OFF
#   ninja -C build-fuzz fuzz_parse fuzz_seeds
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "STRATA_FUZZ=ON needs clang (libFuzzer): configure with CC=clang CXX=clang++")
endif()

set(STRATA_FUZZ_SANITIZERS "address,undefined" CACHE STRING "Sanitizers for the fuzz target, besides fuzzer")
set(STRATA_FUZZ_FLAGS -g -O1 -fno-omit-frame-pointer -fno-sanitize-recover=all)

# The language library again, instrumented for coverage and the sanitizers
# (the normal strata_lang stays uninstrumented).
file(GLOB STRATA_FUZZ_LANG_SOURCES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/lang/*.cpp)
add_library(strata_lang_fuzz STATIC ${STRATA_FUZZ_LANG_SOURCES})
target_include_directories(strata_lang_fuzz PUBLIC ${PROJECT_SOURCE_DIR})
target_compile_definitions(strata_lang_fuzz PUBLIC STRATA_VERSION="${PROJECT_VERSION}")
target_compile_options(strata_lang_fuzz PUBLIC ${STRATA_FUZZ_FLAGS}
  -fsanitize=fuzzer-no-link,${STRATA_FUZZ_SANITIZERS})
target_link_options(strata_lang_fuzz PUBLIC -fsanitize=${STRATA_FUZZ_SANITIZERS})
target_link_libraries(strata_lang_fuzz PRIVATE strata_warnings)

add_executable(fuzz_parse ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_parse.cpp)
target_link_libraries(fuzz_parse PRIVATE strata_lang_fuzz strata_warnings)
target_link_options(fuzz_parse PRIVATE -fsanitize=fuzzer)
set_target_properties(fuzz_parse PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})

# Seed corpus: every script of the repository and the paper's scripts,
# copied into <build>/fuzz-seeds (the fuzzer only reads it).
set(STRATA_FUZZ_PAPER "${PROJECT_SOURCE_DIR}/../shared/spec/paper-scripts.vol" CACHE FILEPATH "The paper's scripts")
add_custom_target(fuzz_seeds
  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -DPAPER=${STRATA_FUZZ_PAPER}
          -DSEEDS=${CMAKE_CURRENT_SOURCE_DIR}/seeds -DOUT=${PROJECT_BINARY_DIR}/fuzz-seeds
          -P ${CMAKE_CURRENT_SOURCE_DIR}/copy_seeds.cmake
  COMMENT "Copying the fuzz seed corpus to ${PROJECT_BINARY_DIR}/fuzz-seeds"
  VERBATIM)
