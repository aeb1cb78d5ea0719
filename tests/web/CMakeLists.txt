# SPDX-License-Identifier: MIT
# Browser tests (web/): headless Debian Chromium driven by playwright-core (from the build
# tree's web/node_modules), against a real `halemu run`, `halemu view`, `halemu run
# --monitor`, `halemu compare` and `halemu campaign`. The fixture run is shared by the report
# and view tests; compare_test and campaign_test make their own (short seated worlds).
find_program(HALEMU_CHROMIUM chromium)
set(web_env
  HALEMU=$<TARGET_FILE:halemu>
  HALEMU_FIRMWARE=$<TARGET_FILE:hal-firmware>
  HALEMU_WORLDS=${PROJECT_SOURCE_DIR}/worlds
  HALEMU_WEB_NODE_MODULES=${HALEMU_WEB_NODE_MODULES}
  HALEMU_RUN_DIR=${CMAKE_CURRENT_BINARY_DIR}/run
  HALEMU_CHROMIUM=${HALEMU_CHROMIUM})
foreach(t run_fixture report_test view_test monitor_test compare_test campaign_test)
  add_test(NAME web.${t} COMMAND ${HALEMU_NODE} ${CMAKE_CURRENT_SOURCE_DIR}/${t}.mjs)
  set_tests_properties(web.${t} PROPERTIES LABELS web ENVIRONMENT "${web_env}" TIMEOUT 120)
endforeach()
set_tests_properties(web.run_fixture PROPERTIES FIXTURES_SETUP web_run)
set_tests_properties(web.report_test web.view_test PROPERTIES FIXTURES_REQUIRED web_run)
# the tests that run a firmware: not at the same time (each runs two at most itself)
set_tests_properties(web.run_fixture web.monitor_test web.compare_test web.campaign_test
                     PROPERTIES RESOURCE_LOCK halemu_web_runs)
