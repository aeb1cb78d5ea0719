// SPDX-License-Identifier: MIT
#pragma once

#include <cstdio>
#include <string>

namespace halemu::emu::cli {

/// What `halemu export mcap` needs (docs/tools.md).
struct McapExportOptions {
  std::string run_dir;   ///< a finished run's folder: summary.json, trace.csv, can.log
  std::string out_path;  ///< the MCAP file (default RUN_DIR/run.mcap)
  std::string node;      ///< Node.js (default $HALEMU_NODE, else the one found at build time)
  /// The bundled writer (web/src/mcap_writer.mjs through esbuild; default $HALEMU_MCAP_WRITER,
  /// else the build tree's)
  std::string writer;
};

/// The run's messages, in time order, as the NDJSON stream the writer reads: one channel
/// declaration per topic, then {"c": channel, "t": log time ns, "m": message}. Topics (docs/
/// tools.md): /robot_description (the body URDF), /tf (foxglove.FrameTransforms of every link
/// from the URDF's joints, the root from trace.csv: x from com_x through the kinematic centre
/// of mass, z = pelvis_z, pitch = trunk_angle), /joint_states (foxglove.JointStates), the
/// trace's columns grouped by what they are (/halemu/joints, /halemu/cop, /halemu/pads,
/// /halemu/loads, /halemu/body, /halemu/firmware, /halemu/bus, /halemu/other: fields named
/// as trace.csv's columns), /log (foxglove.Log: phases, events, faults, verdicts),
/// /verdicts, and every frame of can.log on /can (can_msgs/Frame-shaped, with the DBC name
/// and decoded signals). Also returns the largest |com_z| of the reconstructed pose against
/// trace.csv's com_z (m), a check that the poses are the run's. Throws std::runtime_error
/// naming the file on missing or malformed input (before writing anything to `out`).
struct McapStreamStats {
  std::size_t messages = 0;         ///< messages written
  std::size_t can_frames = 0;       ///< of which CAN frames
  double pose_com_z_error_m = 0.0;  ///< max |com_z(FK) - com_z(trace)| over the rows
  double t_end_s = 0.0;             ///< the last message's time
};
McapStreamStats WriteMcapStream(const std::string& run_dir, std::FILE* out);

/// The defaults: Node.js and the writer from $HALEMU_NODE / $HALEMU_MCAP_WRITER, else the
/// build's.
McapExportOptions DefaultMcapExportOptions();

/// Builds the stream and pipes it through the writer into out_path (via out_path.part,
/// renamed when complete). Returns 0, or 2 (bad input: message on stderr naming the file) or 1
/// (the writer failed). Prints one line on stderr unless quiet.
int ExportMcap(const McapExportOptions& options, bool quiet);

}  // namespace halemu::emu::cli
