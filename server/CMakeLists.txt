# gRPC service layer: the JobService, auth, health and reflection
# (railstab_service, also linked by the CLI for its embedded server) and the
# railstab-server executable.
# cpp-httplib from Debian (libcpp-httplib-dev): a shared library whose
# pkg-config flags (OpenSSL, zlib, brotli support) must match its build.
find_package(PkgConfig REQUIRED)
pkg_check_modules(HTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib)

add_library(railstab_service STATIC
  cosim_reactor.cc
  http_dashboard.cc
  job_service.cc
  metrics.cc
  reflection_auth.cc
  rig_access.cc
  service_host.cc
  status_mapping.cc
  stream_reactors.cc
  token_auth.cc
  worker_fanout.cc
  worker_service.cc)
target_include_directories(railstab_service PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(railstab_service PUBLIC
  railstab_kinds railstab_runner railstab_grpc gRPC::grpc++ gRPC::grpc++_reflection
  PRIVATE PkgConfig::HTTPLIB)

add_executable(railstab-server main.cc)
target_link_libraries(railstab-server PRIVATE railstab_service CLI11::CLI11)
if(TARGET railstab_web)
  add_dependencies(railstab-server railstab_web)
endif()
install(TARGETS railstab-server RUNTIME DESTINATION bin)
