# SPDX-License-Identifier: MIT
# Fault injection (emulator/faults, docs/faults.md), label "faults": specifications, the
# injector at device level, the campaign matrix; and whole runs against hal-firmware.
add_executable(faults_test fault_spec_test.cpp fault_injector_test.cpp campaign_test.cpp batch_test.cpp)
target_link_libraries(faults_test PRIVATE halemu_emu_faults halemu_emu_app halemu_emu_json GTest::gtest_main)
target_compile_options(faults_test PRIVATE ${HALEMU_WARNINGS})
target_compile_definitions(faults_test PRIVATE HALEMU_WORLDS_DIR="${PROJECT_SOURCE_DIR}/worlds")
gtest_discover_tests(faults_test PROPERTIES LABELS faults)

add_executable(faults_run_test fault_run_test.cpp)
target_link_libraries(faults_run_test PRIVATE halemu_test_common halemu_emu_json GTest::gtest_main)
target_compile_options(faults_run_test PRIVATE ${HALEMU_WARNINGS})
target_compile_definitions(faults_run_test PRIVATE
  HALEMU_EXE="$<TARGET_FILE:halemu>"
  HALEMU_FIRMWARE_EXE="$<TARGET_FILE:hal-firmware>")
add_dependencies(faults_run_test halemu hal-firmware)
gtest_discover_tests(faults_run_test PROPERTIES LABELS faults TIMEOUT 300)

# The CI fault campaign (worlds/campaigns/ci.yaml): 52 seated runs, 2 at a time; passes only
# when every run's verdicts hold.
add_test(NAME faults.campaign_ci
         COMMAND $<TARGET_FILE:halemu> campaign ${PROJECT_SOURCE_DIR}/worlds/campaigns/ci.yaml
                 --jobs 2 --out ${CMAKE_CURRENT_BINARY_DIR}/campaign-ci
                 --firmware $<TARGET_FILE:hal-firmware> --no-progress)
set_tests_properties(faults.campaign_ci PROPERTIES LABELS faults PROCESSORS 2 TIMEOUT 900)

# The stop on his feet (worlds/campaigns/phases-ci.yaml): the trial patient standing, six
# runs (a fault-free one and five rows answered by the hold); every verdict must hold.
add_test(NAME faults.campaign_phases
         COMMAND $<TARGET_FILE:halemu> campaign ${PROJECT_SOURCE_DIR}/worlds/campaigns/phases-ci.yaml
                 --jobs 2 --out ${CMAKE_CURRENT_BINARY_DIR}/campaign-phases
                 --firmware $<TARGET_FILE:hal-firmware> --no-progress)
set_tests_properties(faults.campaign_phases PROPERTIES LABELS faults PROCESSORS 2 TIMEOUT 600)

# A campaign on a real Slurm (docs/cluster.md): a single-node cluster of Debian's munged,
# slurmctld and slurmd started by the test in its folder (localhost ports, no cgroups, every
# daemon stopped at the end), worlds/campaigns/slurm-ci.yaml as a job array merged by a
# dependent job and compared with --jobs 2 locally; one task scancel'ed, then --resume.
# Root only (slurmd starts the jobs), as tools/test runs in CI.
add_test(NAME faults.campaign_slurm
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/slurm_campaign_test.sh $<TARGET_FILE:halemu>
                 ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/campaign-slurm)
set_tests_properties(faults.campaign_slurm PROPERTIES LABELS "faults;slurm" PROCESSORS 2
                     TIMEOUT 900)

# A population cut into shards by hand and merged (no scheduler): the merged population.csv
# equals the unsharded one; --list with its replay commands, a missing shard, bad input.
add_test(NAME faults.population_shards
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/population_shards_test.sh $<TARGET_FILE:halemu>
                 ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/population-shards)
set_tests_properties(faults.population_shards PROPERTIES LABELS faults PROCESSORS 2 TIMEOUT 600)

# A population on the same throwaway cluster (docs/cluster.md): 4 wearers on an 8 s trial as a
# job array of 2 tasks merged by `halemu population merge`, population.csv equal to --jobs 2
# locally; one task scancel'ed, named by the merge and the status, then --slurm --resume.
add_test(NAME faults.population_slurm
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/slurm_population_test.sh $<TARGET_FILE:halemu>
                 ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/population-slurm)
set_tests_properties(faults.population_slurm PROPERTIES LABELS "faults;slurm" PROCESSORS 2
                     TIMEOUT 600)

# The transfer sweep's CI subset (worlds/campaigns/transfer-sweep-ci.yaml): faults late in
# the rise and standing with the hands on and off, the master lost for good (the units'
# watchdog holds him); every verdict must hold.
add_test(NAME faults.campaign_sweep
         COMMAND $<TARGET_FILE:halemu> campaign ${PROJECT_SOURCE_DIR}/worlds/campaigns/transfer-sweep-ci.yaml
                 --jobs 2 --out ${CMAKE_CURRENT_BINARY_DIR}/campaign-sweep
                 --firmware $<TARGET_FILE:hal-firmware> --no-progress)
set_tests_properties(faults.campaign_sweep PROPERTIES LABELS faults PROCESSORS 2 TIMEOUT 600)
