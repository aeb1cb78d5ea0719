# SPDX-License-Identifier: MIT
# Benchmarks (label "benchmark"; figures, not assertions: a run fails only when the thing
# measured fails to run). docs/performance.md says what each figure means and its target.
#   ctest --test-dir build -L benchmark --output-on-failure
find_package(benchmark REQUIRED)

# the codec and the bus model per frame and per period (Google Benchmark)
add_executable(codec_bench codec_bench.cpp)
target_link_libraries(codec_bench PRIVATE halemu::bus benchmark::benchmark)
target_compile_options(codec_bench PRIVATE ${HALEMU_WARNINGS})
add_test(NAME benchmark.codec
  COMMAND codec_bench --benchmark_min_time=0.05
          --benchmark_out=${CMAKE_CURRENT_BINARY_DIR}/codec_bench.json --benchmark_out_format=json)
set_tests_properties(benchmark.codec PROPERTIES LABELS benchmark)

# instructions per lockstep period of both processes, outside the physics in halemu
# (callgrind: the same count whatever the machine's load; issue 23's budget is <= 40k).
# Not in the sanitized tree: valgrind does not run AddressSanitizer binaries.
if(NOT HALEMU_SANITIZE)
  add_test(NAME benchmark.callgrind_loop
    COMMAND ${CMAKE_COMMAND} -E env JSON=${CMAKE_CURRENT_BINARY_DIR}/callgrind_loop.json
            HALEMU=$<TARGET_FILE:halemu> HALEMU_FIRMWARE=$<TARGET_FILE:hal-firmware>
            ${PROJECT_SOURCE_DIR}/tools/bench-callgrind-loop ${CMAKE_BINARY_DIR} 1)
  set_tests_properties(benchmark.callgrind_loop PROPERTIES LABELS benchmark TIMEOUT 600)
endif()

# the hand-over floor of a lockstep on one CPU: two processes (or threads) passing a turn
# through shared memory with the shm bus's futex protocol, or sched_yield
# (docs/performance.md, session 10; run by hand: its figures need a quiet machine)
add_executable(handoff_bench handoff_bench.cpp)
target_compile_options(handoff_bench PRIVATE ${HALEMU_WARNINGS})
add_test(NAME benchmark.handoff COMMAND handoff_bench --round-trips 2000)
set_tests_properties(benchmark.handoff PROPERTIES LABELS benchmark)
