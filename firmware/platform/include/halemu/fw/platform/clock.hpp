// SPDX-License-Identifier: MIT
#pragma once

#include <cstdint>

/// The platform clock: the only code of the firmware that reads time (CLOCK_MONOTONIC).
namespace halemu::fw {

/// Monotonic time, us (CLOCK_MONOTONIC; arbitrary origin, never jumps).
uint64_t MonotonicUs();

/// Sleeps until monotonic time `t_us` (clock_nanosleep TIMER_ABSTIME, so no drift
/// accumulates). Returns early (false) if a signal interrupted the sleep; true when reached.
bool SleepUntilUs(uint64_t t_us);

}  // namespace halemu::fw
