// SPDX-License-Identifier: MIT
/** The firmware's fault bits by bit number (docs/safety.md, "Fault bits"). */
export const FAULT_NAMES = ['estop', 'unit timeout', 'unit reported', 'pot range', 'pot jump',
  'joint speed', 'torque tracking', 'overcurrent', 'shoe timeout', 'FRF range', 'FRF plausibility',
  'accel timeout', 'accel magnitude', 'trunk consistency', 'comm integrity', 'asymmetry',
  'tracking error', 'deadline', 'self test', 'params', 'descent overrun', 'transfer timeout'];
