# The simulation library: one folder per domain, no gRPC.
file(GLOB_RECURSE RAILSTAB_LIB_SOURCES CONFIGURE_DEPENDS
  ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
add_library(railstab_lib STATIC ${RAILSTAB_LIB_SOURCES})
target_include_directories(railstab_lib PUBLIC ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(railstab_lib
  PUBLIC Eigen3::Eigen railstab_proto spdlog::spdlog fmt::fmt Threads::Threads
         SQLite::SQLite3 Pagmo::pagmo lapacke)
