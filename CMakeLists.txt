cmake_minimum_required(VERSION 3.22)
project(Strata VERSION 0.1.0 LANGUAGES C CXX)

# --- defaults -------------------------------------------------------------
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
find_program(CCACHE_PROGRAM ccache)
if(CCACHE_PROGRAM)
  set(CMAKE_CXX_COMPILER_LAUNCHER ${CCACHE_PROGRAM})
  set(CMAKE_C_COMPILER_LAUNCHER ${CCACHE_PROGRAM})
endif()
option(STRATA_FUZZ "Build the libFuzzer target (needs clang)" OFF)
option(STRATA_BENCH "Build the benchmarks in bench/" ON)

# --- dependencies (all from Debian packages; tools/setup.sh installs them) --
# A missing library fails here, at configure time, naming the package.
macro(strata_require found pkg what)
  if(NOT ${found})
    message(FATAL_ERROR "Strata needs ${what}: install the Debian package '${pkg}' (run tools/setup.sh)")
  endif()
endmacro()

find_package(Threads REQUIRED)
find_package(Eigen3 3.3 CONFIG QUIET)
strata_require(Eigen3_FOUND libeigen3-dev "Eigen")
# TBB before OpenVDB's module folder, whose FindTBB would shadow the config.
find_package(TBB CONFIG QUIET)
strata_require(TBB_FOUND libtbb-dev "oneTBB")
find_package(CGAL CONFIG QUIET)
strata_require(CGAL_FOUND libcgal-dev "CGAL")
# After CGAL, OpenMesh must be found in CONFIG mode (targets OpenMeshCore/Tools).
find_package(OpenMesh CONFIG QUIET)
strata_require(OpenMesh_FOUND libopenmesh-dev "OpenMesh")
find_package(Ceres CONFIG QUIET)
strata_require(Ceres_FOUND libceres-dev "Ceres Solver")
find_package(glm CONFIG QUIET)
strata_require(glm_FOUND libglm-dev "GLM")
find_path(TETGEN_INCLUDE_DIR tetgen.h)
find_library(TETGEN_LIBRARY NAMES tet)
if(TETGEN_INCLUDE_DIR AND TETGEN_LIBRARY)
  set(TETGEN_FOUND TRUE)
endif()
strata_require(TETGEN_FOUND libtet1.5-dev "TetGen")
list(APPEND CMAKE_MODULE_PATH "/usr/lib/${CMAKE_LIBRARY_ARCHITECTURE}/cmake/OpenVDB")
find_package(OpenVDB QUIET)
strata_require(OpenVDB_FOUND "libopenvdb-dev libboost-iostreams-dev" "OpenVDB")
find_package(ZLIB QUIET)
strata_require(ZLIB_FOUND zlib1g-dev "zlib")
# Ceres' config already defines SuiteSparse::CHOLMOD; only look it up if not.
if(NOT TARGET SuiteSparse::CHOLMOD)
  find_library(CHOLMOD_LIBRARY cholmod)
  find_path(CHOLMOD_INCLUDE_DIR cholmod.h PATH_SUFFIXES suitesparse)
  strata_require(CHOLMOD_LIBRARY libsuitesparse-dev "CHOLMOD (SuiteSparse)")
  add_library(SuiteSparse::CHOLMOD UNKNOWN IMPORTED)
  set_target_properties(SuiteSparse::CHOLMOD PROPERTIES IMPORTED_LOCATION ${CHOLMOD_LIBRARY}
    INTERFACE_INCLUDE_DIRECTORIES ${CHOLMOD_INCLUDE_DIR})
endif()
add_library(strata_tetgen INTERFACE)
target_include_directories(strata_tetgen SYSTEM INTERFACE ${TETGEN_INCLUDE_DIR})
target_link_libraries(strata_tetgen INTERFACE ${TETGEN_LIBRARY})
target_compile_definitions(strata_tetgen INTERFACE TETLIBRARY)

# --- warnings on our own code only ------------------------------------------
add_library(strata_warnings INTERFACE)
target_compile_options(strata_warnings INTERFACE -Wall -Wextra)

# --- libraries: one per top-level folder ------------------------------------
file(GLOB STRATA_LANG_SOURCES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/lang/*.cpp)
add_library(strata_lang STATIC ${STRATA_LANG_SOURCES})
target_include_directories(strata_lang PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(strata_lang PRIVATE strata_warnings)
target_compile_definitions(strata_lang PUBLIC STRATA_VERSION="${PROJECT_VERSION}")

# runtime/: CGAL- and OpenVDB-using code lives in files named *_cgal.cpp and
# *_vdb.cpp so those heavy headers are compiled only where they are needed.
file(GLOB STRATA_RUNTIME_SOURCES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/runtime/*.cpp)
add_library(strata_runtime STATIC ${STRATA_RUNTIME_SOURCES})
target_include_directories(strata_runtime PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(strata_runtime
  PUBLIC TBB::tbb Threads::Threads
  PRIVATE strata_warnings Eigen3::Eigen CGAL::CGAL OpenMeshCore OpenMeshTools OpenVDB::openvdb
          strata_tetgen ZLIB::ZLIB ${CMAKE_DL_LIBS})
target_compile_definitions(strata_runtime PRIVATE _USE_MATH_DEFINES)

file(GLOB STRATA_OPERATOR_SOURCES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/operators/*.cpp)
if(STRATA_OPERATOR_SOURCES)
  add_library(strata_operators STATIC ${STRATA_OPERATOR_SOURCES})
else()
  add_library(strata_operators INTERFACE)
endif()
if(STRATA_OPERATOR_SOURCES)
  target_include_directories(strata_operators PUBLIC ${PROJECT_SOURCE_DIR})
  target_link_libraries(strata_operators PUBLIC strata_runtime PRIVATE strata_warnings
    Eigen3::Eigen Ceres::ceres SuiteSparse::CHOLMOD glm::glm)
else()
  target_link_libraries(strata_operators INTERFACE strata_runtime)
endif()

# --- the strata executable: CLI + binding of descriptions to the runtime ----
file(GLOB STRATA_CLI_SOURCES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/lang/cli/*.cpp)
list(FILTER STRATA_CLI_SOURCES EXCLUDE REGEX "main\\.cpp$")
add_library(strata_cli STATIC ${STRATA_CLI_SOURCES})
target_link_libraries(strata_cli PUBLIC strata_lang strata_runtime strata_operators PRIVATE strata_warnings)
add_executable(strata ${PROJECT_SOURCE_DIR}/lang/cli/main.cpp)
target_link_libraries(strata PRIVATE strata_cli strata_warnings)
set_target_properties(strata PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})

# --- tests, benchmarks, fuzzer ----------------------------------------------
enable_testing()
add_subdirectory(tests)
if(STRATA_BENCH)
  add_subdirectory(bench)
endif()
if(STRATA_FUZZ)
  add_subdirectory(tests/fuzz)
endif()
