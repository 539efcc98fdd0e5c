include(GoogleTest)
# Unit tests mirror src/: tests/unit/<domain>/<name>_test.cc, one binary.
file(GLOB_RECURSE RAILSTAB_UNIT_TESTS CONFIGURE_DEPENDS
  ${CMAKE_CURRENT_SOURCE_DIR}/unit/*.cc)
# The self-contained modules (src/CMakeLists.txt) have a test binary each.
foreach(module contact indices)
  list(FILTER RAILSTAB_UNIT_TESTS EXCLUDE REGEX "/unit/${module}/")
  file(GLOB module_tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/unit/${module}/*.cc)
  if(module_tests)
    add_executable(railstab_${module}_tests ${module_tests})
    target_link_libraries(railstab_${module}_tests PRIVATE
      railstab_${module} GTest::gtest GTest::gtest_main GTest::gmock)
    target_compile_definitions(railstab_${module}_tests PRIVATE
      RAILSTAB_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
    gtest_discover_tests(railstab_${module}_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS unit)
  endif()
endforeach()
# Hardware in the loop (src/hil/, emulator/): its own binary, which needs
# only railstab_hil, the emulator's library and railstab_lib, not the job
# runner or the API.
list(FILTER RAILSTAB_UNIT_TESTS EXCLUDE REGEX "/unit/hil/")
file(GLOB hil_tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/unit/hil/*.cc)
add_executable(railstab_hil_tests ${hil_tests})
target_link_libraries(railstab_hil_tests PRIVATE railstab_emulator GTest::gtest GTest::gtest_main)
gtest_discover_tests(railstab_hil_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS unit)
add_executable(railstab_unit_tests ${RAILSTAB_UNIT_TESTS})
target_link_libraries(railstab_unit_tests PRIVATE
  railstab_kinds GTest::gtest GTest::gtest_main GTest::gmock)
target_compile_definitions(railstab_unit_tests PRIVATE
  RAILSTAB_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
gtest_discover_tests(railstab_unit_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS unit)
# The concurrency suites alone, for the ThreadSanitizer run (scripts/tsan.sh):
# they need only the runner layer, so that build skips the adapter, the kinds,
# HIL and the other tests. Not in the default build: the same tests run in
# railstab_unit_tests.
add_executable(railstab_concurrency_tests EXCLUDE_FROM_ALL
  unit/runner/event_feed_test.cc
  unit/runner/job_store_test.cc
  unit/runner/job_checkpoint_test.cc
  unit/runner/job_runner_test.cc
  unit/control/sampled_loop_test.cc)
target_link_libraries(railstab_concurrency_tests PRIVATE
  railstab_runner GTest::gtest GTest::gtest_main GTest::gmock)
target_compile_definitions(railstab_concurrency_tests PRIVATE
  RAILSTAB_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# The layers (README.md, Layout). `layering`: no file includes a layer it must
# not. `link_<target>`: each layer's whole archive links with only its declared
# dependencies, so a dependency used but not declared fails the build.
find_package(Python3 REQUIRED COMPONENTS Interpreter)
add_test(NAME layering
  COMMAND Python3::Interpreter ${CMAKE_CURRENT_SOURCE_DIR}/layering/check_layering.py
          ${PROJECT_SOURCE_DIR})
set_tests_properties(layering PROPERTIES LABELS unit)
foreach(layer lib runner adapter kinds hil)
  add_executable(railstab_link_${layer} layering/link_check.cc)
  target_link_libraries(railstab_link_${layer} PRIVATE
    "$<LINK_LIBRARY:WHOLE_ARCHIVE,railstab_${layer}>")
  add_test(NAME link_${layer} COMMAND railstab_link_${layer})
  set_tests_properties(link_${layer} PROPERTIES LABELS unit)
endforeach()

if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/integration/CMakeLists.txt)
  add_subdirectory(integration)
endif()

# deploy/k8s/ checked without a cluster: field names against Debian's
# python3-kubernetes models, flags and ports against railstab-server --help
# (docs/deploy.md). Debian's interpreter: python3-yaml, python3-kubernetes.
add_test(NAME k8s_manifests
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/deploy/check_k8s_manifests.py
          ${PROJECT_SOURCE_DIR}/deploy/k8s $<TARGET_FILE:railstab-server>)
set_tests_properties(k8s_manifests PROPERTIES LABELS unit)
