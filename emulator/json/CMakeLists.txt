# SPDX-License-Identifier: MIT
# emulator/json: the JSON text helpers every writer of JSON shares (summary.json, the
# comparison and campaign files, the report pages' data): one string escape, the strictest
# (safe inside an HTML <script>), and one number format.
add_library(halemu_emu_json STATIC src/json_text.cpp)
target_include_directories(halemu_emu_json PUBLIC include)
target_compile_options(halemu_emu_json PRIVATE ${HALEMU_WARNINGS})
