# Benchmarks: each reports ratios against a baseline run in the same program.
file(GLOB bench_srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
foreach(src ${bench_srcs})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE strata_cli strata_warnings CGAL::CGAL OpenVDB::openvdb OpenMeshCore)
endforeach()
