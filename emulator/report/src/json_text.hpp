// SPDX-License-Identifier: MIT
#pragma once
// The report's JSON helpers are the emulator's shared ones (emulator/json): json::Str,
// json::Num, json::NumArray, json::Object, found from namespace halemu::emu::report.
#include "halemu/emu/json_text.hpp"
