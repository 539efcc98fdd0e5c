# Benchmarks: built with the project, run by hand (see bench/README.md).
file(GLOB RAILSTAB_BENCHES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_bench.cc)
foreach(src ${RAILSTAB_BENCHES})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE railstab_lib benchmark::benchmark)
endforeach()
