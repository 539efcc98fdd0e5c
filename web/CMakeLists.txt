# The dashboard page (docs/dashboard.md): web/src/ copied next to
# railstab-server as <build>/server/web/, with uPlot from npm (the version
# pinned by package.json and package-lock.json) in its vendor/ folder. The
# npm step runs `npm ci` in <build>/web-npm; when npm is missing or fails
# (no network), the build goes on without uPlot and the page says so.
option(RAILSTAB_WEB_NPM "Install the dashboard's npm packages (uPlot, playwright-core) at build time" ON)

set(RAILSTAB_WEB_DIR ${PROJECT_BINARY_DIR}/server/web CACHE INTERNAL "dashboard files")
set(RAILSTAB_WEB_NPM_DIR ${PROJECT_BINARY_DIR}/web-npm CACHE INTERNAL "dashboard npm folder")
find_program(RAILSTAB_NPM npm)

set(page_sources index.html app.js style.css)
set(page_outputs)
foreach(f ${page_sources})
  add_custom_command(OUTPUT ${RAILSTAB_WEB_DIR}/${f}
    COMMAND ${CMAKE_COMMAND} -E copy ${CMAKE_CURRENT_SOURCE_DIR}/src/${f} ${RAILSTAB_WEB_DIR}/${f}
    DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/${f}
    COMMENT "dashboard: ${f}")
  list(APPEND page_outputs ${RAILSTAB_WEB_DIR}/${f})
endforeach()

set(npm_tool "")
if(RAILSTAB_WEB_NPM AND RAILSTAB_NPM)
  set(npm_tool ${RAILSTAB_NPM})
endif()
add_custom_command(OUTPUT ${RAILSTAB_WEB_NPM_DIR}/npm.stamp
  COMMAND ${CMAKE_COMMAND} -DSOURCE=${CMAKE_CURRENT_SOURCE_DIR} -DNPM_DIR=${RAILSTAB_WEB_NPM_DIR}
          -DWEB_DIR=${RAILSTAB_WEB_DIR} -DNPM=${npm_tool} -P ${CMAKE_CURRENT_SOURCE_DIR}/npm_ci.cmake
  DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/package.json ${CMAKE_CURRENT_SOURCE_DIR}/package-lock.json
          ${CMAKE_CURRENT_SOURCE_DIR}/npm_ci.cmake
  COMMENT "dashboard: npm ci (uPlot)")

add_custom_target(railstab_web ALL DEPENDS ${page_outputs} ${RAILSTAB_WEB_NPM_DIR}/npm.stamp)
install(DIRECTORY ${RAILSTAB_WEB_DIR}/ DESTINATION bin/web)
