# Integration tests: the real railstab-server on a free loopback port, driven
# by the real CLI and a C++ client. Label `integration`; each test has a
# timeout. Run: ctest --test-dir BUILD -L integration
add_executable(railstab_integration_tests
  harness.cc
  cosim_test.cc
  service_round_trip_test.cc
  service_concurrency_test.cc
  service_lifecycle_test.cc
  service_validation_test.cc
  service_auth_test.cc
  service_optimisation_test.cc
  service_optimisation_cli_test.cc
  service_export_test.cc
  service_loop_bounds_test.cc
  service_interruption_test.cc
  service_actuator_test.cc
  service_admin_test.cc
  service_fanout_test.cc
  service_sweep_test.cc
  service_sweep_fanout_test.cc
  hil_session_test.cc)
target_link_libraries(railstab_integration_tests PRIVATE
  railstab_client railstab_hil GTest::gtest GTest::gtest_main gRPC::grpc++_reflection)
target_compile_definitions(railstab_integration_tests PRIVATE
  RAILSTAB_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  RAILSTAB_SERVER_BIN="$<TARGET_FILE:railstab-server>"
  RAILSTAB_CLI_BIN="$<TARGET_FILE:railstab>"
  RAILSTAB_EMULATOR_BIN="$<TARGET_FILE:railstab-actuator-emulator>")
add_dependencies(railstab_integration_tests railstab-server railstab railstab-actuator-emulator)
gtest_discover_tests(railstab_integration_tests DISCOVERY_TIMEOUT 60
  TEST_FILTER "-HilSessionTest.*:ServiceSweepFanout.*"
  PROPERTIES LABELS integration TIMEOUT 120)
# A sweep fanned out to three workers: four servers busy at once, and a
# worker killed while a point of about a second runs on it; alone, so
# that the point is still running when the kill lands.
gtest_discover_tests(railstab_integration_tests DISCOVERY_TIMEOUT 60 TEST_FILTER "ServiceSweepFanout.*"
  PROPERTIES LABELS integration TIMEOUT 240 RUN_SERIAL TRUE)
# The HIL sessions run at 1 kHz against the wall clock, with rules on late
# wakes and overruns: alone, never beside another test (a headless browser
# beside them made a 1 kHz loop overrun 5 cycles in a row).
gtest_discover_tests(railstab_integration_tests DISCOVERY_TIMEOUT 60 TEST_FILTER "HilSessionTest.*"
  PROPERTIES LABELS integration TIMEOUT 180 RUN_SERIAL TRUE)

# Hardware in the loop: the real actuator emulator on loopback, driven by a
# master written on the codec. Needs neither the server nor gRPC.
add_executable(railstab_hil_integration_tests hil_emulator_test.cc)
target_link_libraries(railstab_hil_integration_tests PRIVATE
  railstab_hil GTest::gtest GTest::gtest_main)
target_compile_definitions(railstab_hil_integration_tests PRIVATE
  RAILSTAB_EMULATOR_BIN="$<TARGET_FILE:railstab-actuator-emulator>")
add_dependencies(railstab_hil_integration_tests railstab-actuator-emulator)
gtest_discover_tests(railstab_hil_integration_tests DISCOVERY_TIMEOUT 60
  PROPERTIES LABELS integration TIMEOUT 120)

# The Python client (client/python/, docs/python-client.md) against the real
# server: pytest on Debian's interpreter with the package the build assembled
# in <build>/python. Needs the targets railstab-server and railstab_python.
if(TARGET railstab_python)
  add_test(NAME python_client
    COMMAND ${RAILSTAB_PYTHON} -m pytest -p no:cacheprovider -v
            --rootdir ${CMAKE_CURRENT_SOURCE_DIR}/python ${CMAKE_CURRENT_SOURCE_DIR}/python)
  set_tests_properties(python_client PROPERTIES LABELS integration TIMEOUT 300
    ENVIRONMENT "PYTHONPATH=${PROJECT_BINARY_DIR}/python;PYTHONDONTWRITEBYTECODE=1;RAILSTAB_SERVER_BIN=$<TARGET_FILE:railstab-server>;RAILSTAB_SOURCE_DIR=${PROJECT_SOURCE_DIR}")
endif()

# The dashboard (--http, docs/dashboard.md) against the real server: the
# HTTP API, /metrics and auth (pytest), and the page in Debian's headless
# chromium driven by playwright-core (browser_test.py runs `npm ci` in
# <build>/web-npm first; exit 77, SKIP, only when chromium or the npm
# packages are absent). Screenshots: <build>/test-artifacts/dashboard/.
if(TARGET railstab_python)
  set(dashboard_env
    "PYTHONPATH=${PROJECT_BINARY_DIR}/python;PYTHONDONTWRITEBYTECODE=1;RAILSTAB_SERVER_BIN=$<TARGET_FILE:railstab-server>;RAILSTAB_SOURCE_DIR=${PROJECT_SOURCE_DIR}")
  add_test(NAME dashboard_http
    COMMAND ${RAILSTAB_PYTHON} -m pytest -p no:cacheprovider -v
            --rootdir ${CMAKE_CURRENT_SOURCE_DIR}/dashboard ${CMAKE_CURRENT_SOURCE_DIR}/dashboard/test_http.py)
  set_tests_properties(dashboard_http PROPERTIES LABELS integration TIMEOUT 300
    ENVIRONMENT "${dashboard_env}")
  add_test(NAME dashboard_browser
    COMMAND ${RAILSTAB_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/dashboard/browser_test.py)
  set_tests_properties(dashboard_browser PROPERTIES LABELS integration TIMEOUT 400
    SKIP_RETURN_CODE 77 RUN_SERIAL ON
    ENVIRONMENT "${dashboard_env};RAILSTAB_WEB_NPM_DIR=${RAILSTAB_WEB_NPM_DIR};RAILSTAB_NPM=${RAILSTAB_NPM};RAILSTAB_ARTIFACTS=${PROJECT_BINARY_DIR}/test-artifacts/dashboard")
endif()
