# SPDX-License-Identifier: MIT
# emulator/report: what people look at (docs/report.md). The run report (report.html), the
# replay viewer and the live patient monitor: data extraction from a run's outputs in C++,
# the drawing in web/ (ECharts, bundled with esbuild at build time and embedded here).
find_package(yaml-cpp REQUIRED)
pkg_check_modules(HTTPLIB REQUIRED IMPORTED_TARGET GLOBAL cpp-httplib)
find_program(HALEMU_NODE node REQUIRED)
find_program(HALEMU_NPM npm REQUIRED)

# web/: npm ci into the build tree (network to the npm registry only here, cached in
# build/web/npm-cache), then the esbuild bundle
set(web_src ${PROJECT_SOURCE_DIR}/web)
set(web_bin ${PROJECT_BINARY_DIR}/web)
set(web_dist ${web_bin}/dist)
file(GLOB web_sources CONFIGURE_DEPENDS ${web_src}/src/*.js ${web_src}/src/*.css)
# the npm step runs in web_bin: Ninja makes an output's folder before running its command,
# Makefiles do not, so the folder exists from configure time on
file(MAKE_DIRECTORY ${web_bin})
add_custom_command(
  OUTPUT ${web_bin}/node_modules/.halemu-npm-ci
  COMMAND ${CMAKE_COMMAND} -E copy ${web_src}/package.json ${web_src}/package-lock.json ${web_bin}/
  COMMAND ${HALEMU_NPM} ci --no-audit --no-fund --loglevel=error --cache ${web_bin}/npm-cache
  COMMAND ${CMAKE_COMMAND} -E touch ${web_bin}/node_modules/.halemu-npm-ci
  WORKING_DIRECTORY ${web_bin}
  DEPENDS ${web_src}/package.json ${web_src}/package-lock.json
  COMMENT "web: npm ci (ECharts, esbuild, playwright-core, @mcap/core, @foxglove/schemas) into ${web_bin}"
  VERBATIM)
add_custom_command(
  OUTPUT ${web_dist}/report.js ${web_dist}/report.css ${web_dist}/monitor.js ${web_dist}/monitor.css
         ${web_dist}/compare.js ${web_dist}/compare.css ${web_dist}/campaign.js ${web_dist}/campaign.css
         ${web_dist}/mcap-writer.cjs ${web_dist}/wasm-zstd.wasm
  COMMAND ${HALEMU_NODE} ${web_src}/build.mjs --out ${web_dist} --node-modules ${web_bin}/node_modules
  DEPENDS ${web_bin}/node_modules/.halemu-npm-ci ${web_src}/build.mjs ${web_sources}
  COMMENT "web: esbuild bundle of the report, monitor, compare and campaign pages, the MCAP writer"
  VERBATIM)
set(web_assets_cpp ${CMAKE_CURRENT_BINARY_DIR}/web_assets.cpp)
add_custom_command(
  OUTPUT ${web_assets_cpp}
  COMMAND ${CMAKE_COMMAND} -DOUT=${web_assets_cpp} -DDIST=${web_dist}
          -P ${CMAKE_CURRENT_SOURCE_DIR}/embed_assets.cmake
  DEPENDS ${web_dist}/report.js ${web_dist}/report.css ${web_dist}/monitor.js
          ${web_dist}/monitor.css ${web_dist}/compare.js ${web_dist}/compare.css
          ${web_dist}/campaign.js ${web_dist}/campaign.css ${CMAKE_CURRENT_SOURCE_DIR}/embed_assets.cmake
  COMMENT "web: embedding the bundles"
  VERBATIM)
add_custom_target(halemu_web_bundle DEPENDS ${web_dist}/report.js ${web_dist}/mcap-writer.cjs)
# halemu export mcap runs the writer from the build tree (or $HALEMU_MCAP_WRITER)
set(HALEMU_MCAP_WRITER ${web_dist}/mcap-writer.cjs CACHE INTERNAL "")

add_library(halemu_emu_report
  src/report_data.cpp
  src/report_html.cpp
  src/live_monitor.cpp
  src/aggregate_reports.cpp
  ${web_assets_cpp}
)
target_include_directories(halemu_emu_report PUBLIC include PRIVATE src)
target_link_libraries(halemu_emu_report PUBLIC halemu_emu_plant PRIVATE halemu_emu_json yaml-cpp
                      PkgConfig::HTTPLIB)
target_compile_options(halemu_emu_report PRIVATE ${HALEMU_WARNINGS})
# a raw string of a few hundred kB is beyond ISO C++'s minimum, fine for GCC and Clang
set_source_files_properties(${web_assets_cpp} PROPERTIES COMPILE_OPTIONS "-Wno-overlength-strings")
# for the browser tests (tests/web): node_modules with playwright-core
set(HALEMU_WEB_NODE_MODULES ${web_bin}/node_modules CACHE INTERNAL "")
