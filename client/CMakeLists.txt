# The railstab CLI. railstab_client (everything but main) is also used by the
# integration tests; it links railstab_service for the embedded server.
add_library(railstab_client STATIC
  commands.cc
  connection.cc
  health_check.cc
  job_client.cc
  json_output.cc
  latency_check.cc
  output.cc
  progress_display.cc
  service_commands.cc
  spec_file.cc)
target_include_directories(railstab_client PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
# The CLI uses the conversion layer (spec files, JSON output) and the server
# (embedded); it includes nothing of the runner or the kinds.
target_link_libraries(railstab_client PUBLIC railstab_adapter railstab_hil railstab_service)

add_executable(railstab main.cc)
target_link_libraries(railstab PRIVATE railstab_client CLI11::CLI11)
install(TARGETS railstab RUNTIME DESTINATION bin)
# `railstab plot` runs this script (service_commands.h): next to the binary
# in the build tree, in share/railstab when installed.
configure_file(plot/plot_results.py ${CMAKE_CURRENT_BINARY_DIR}/plot_results.py COPYONLY)
install(PROGRAMS plot/plot_results.py DESTINATION share/railstab)
