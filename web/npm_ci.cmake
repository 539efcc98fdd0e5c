# Runs `npm ci` for the dashboard (web/CMakeLists.txt) and copies uPlot's
# built files into the page's vendor/ folder. Never fails the build: without
# npm or network the page goes without uPlot and says so.
file(MAKE_DIRECTORY ${NPM_DIR} ${WEB_DIR}/vendor)
file(COPY ${SOURCE}/package.json ${SOURCE}/package-lock.json DESTINATION ${NPM_DIR})
if(NPM)
  execute_process(COMMAND ${NPM} ci --no-audit --no-fund --ignore-scripts
    WORKING_DIRECTORY ${NPM_DIR} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err
    TIMEOUT 300)
  if(NOT rc EQUAL 0)
    message(WARNING "dashboard: npm ci failed (${rc}); the page will have no plots.\n${err}")
  endif()
else()
  message(WARNING "dashboard: npm not found or RAILSTAB_WEB_NPM=OFF; the page will have no plots")
endif()
set(dist ${NPM_DIR}/node_modules/uplot/dist)
foreach(f uPlot.esm.js uPlot.min.css)
  if(EXISTS ${dist}/${f})
    file(COPY ${dist}/${f} DESTINATION ${WEB_DIR}/vendor)
  else()
    file(REMOVE ${WEB_DIR}/vendor/${f})
  endif()
endforeach()
file(WRITE ${NPM_DIR}/npm.stamp "")
