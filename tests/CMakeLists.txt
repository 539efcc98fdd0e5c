# Unit tests mirror src/: tests/unit/<domain>/<name>_test.cc, one binary.
file(GLOB_RECURSE RAILSTAB_UNIT_TESTS CONFIGURE_DEPENDS
  ${CMAKE_CURRENT_SOURCE_DIR}/unit/*.cc)
add_executable(railstab_unit_tests ${RAILSTAB_UNIT_TESTS})
target_link_libraries(railstab_unit_tests PRIVATE
  railstab_kinds GTest::gtest GTest::gtest_main GTest::gmock)
target_compile_definitions(railstab_unit_tests PRIVATE
  RAILSTAB_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
include(GoogleTest)
gtest_discover_tests(railstab_unit_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS unit)

if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/integration/CMakeLists.txt)
  add_subdirectory(integration)
endif()
