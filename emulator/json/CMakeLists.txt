# SPDX-License-Identifier: MIT
# emulator/json: every JSON file halemu writes or reads goes through nlohmann-json (Debian's
# nlohmann-json3-dev): json.hpp (the document type, reading a file with the error naming file,
# line and column, writing one, the report pages' compact text) and json_text.hpp (a string or
# a number as JSON writes it, in messages and command lines).
find_package(nlohmann_json 3 CONFIG REQUIRED)
add_library(halemu_emu_json STATIC src/json.cpp src/json_text.cpp)
target_include_directories(halemu_emu_json PUBLIC include)
target_link_libraries(halemu_emu_json PUBLIC nlohmann_json::nlohmann_json)
target_compile_options(halemu_emu_json PRIVATE ${HALEMU_WARNINGS})
