# GoogleTest suites under ctest. One executable per folder; files are globbed
# so each area adds tests without touching this file.
find_package(GTest REQUIRED)
include(GoogleTest)

set(STRATA_SHARED_DIR "${PROJECT_SOURCE_DIR}/../shared" CACHE PATH "Folder holding shared/data (tests skip where absent)")
find_program(DEBIAN_PYTHON NAMES python3 PATHS /usr/bin NO_DEFAULT_PATH)

function(strata_test_suite name folder)
  file(GLOB srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${folder}/*.cpp)
  if(NOT srcs)
    return()
  endif()
  add_executable(${name} ${srcs} ${CMAKE_CURRENT_SOURCE_DIR}/support/test_support.cpp)
  target_link_libraries(${name} PRIVATE ${ARGN} GTest::gtest GTest::gtest_main strata_warnings)
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_definitions(${name} PRIVATE
    STRATA_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    STRATA_BINARY_DIR="${PROJECT_BINARY_DIR}"
    STRATA_SHARED_DIR="${STRATA_SHARED_DIR}"
    STRATA_EXE="$<TARGET_FILE:strata>"
    STRATA_PYTHON="${DEBIAN_PYTHON}")
  add_dependencies(${name} strata)
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
endfunction()

strata_test_suite(test_lang lang strata_lang)
strata_test_suite(test_runtime runtime strata_runtime)
strata_test_suite(test_cli cli strata_cli)
strata_test_suite(test_operators operators strata_operators)
