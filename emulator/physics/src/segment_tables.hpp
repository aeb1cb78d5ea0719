// SPDX-License-Identifier: MIT
#pragma once

/// Anthropometric tables behind BodyParams (internal to emulator/physics). Sources and
/// reasoning: docs/model.md.
namespace halemu::emu::deleva {

/// One de Leva (1996, J Biomech 29:1223, Table 4, males) segment: mass as a fraction of
/// body mass, CoM as a fraction of the segment length from the proximal end point (foot:
/// from the heel), radii of gyration as fractions of the segment length; length as a
/// fraction of stature (de Leva's mean segment length / mean stature 1741 mm).
struct Segment {
  double mass_fraction;
  double com_fraction;
  double r_sagittal;      ///< about the medio-lateral axis (y): the one the motion uses
  double r_frontal;       ///< about the antero-posterior axis ("transverse" in de Leva)
  double r_longitudinal;  ///< about the segment's long axis
  double length_ratio;    ///< segment length / stature (used for HAT and the arms only)
};

// trunk: cervicale (proximal) to mid-hip
inline constexpr Segment kTrunk{0.4346, 0.5138, 0.328, 0.306, 0.169, 531.9 / 1741.0};
// head: vertex (proximal) to cervicale
inline constexpr Segment kHead{0.0694, 0.5002, 0.303, 0.315, 0.261, 242.9 / 1741.0};
inline constexpr Segment kUpperArm{0.0271, 0.5772, 0.285, 0.269, 0.158, 281.7 / 1741.0};
inline constexpr Segment kForearm{0.0162, 0.4574, 0.276, 0.265, 0.121, 268.9 / 1741.0};
inline constexpr Segment kHand{0.0061, 0.7900, 0.628, 0.513, 0.401, 86.2 / 1741.0};
// legs: the spec table (shank to the lateral malleolus, foot heel to toe tip)
inline constexpr Segment kThigh{0.1416, 0.4095, 0.329, 0.329, 0.149, 422.2 / 1741.0};
inline constexpr Segment kShank{0.0433, 0.4459, 0.255, 0.249, 0.103, 434.0 / 1741.0};
inline constexpr Segment kFoot{0.0137, 0.4415, 0.257, 0.245, 0.124, 258.1 / 1741.0};

/// Winter (2009, Biomechanics and Motor Control of Human Movement, Fig. 4.1) proportions
/// of stature H used for the leg geometry (consistent with the spec's foot facts).
inline constexpr double kThighLengthRatio = 0.245;     ///< hip joint to knee joint
inline constexpr double kShankLengthRatio = 0.246;     ///< knee joint to ankle
inline constexpr double kAnkleHeightRatio = 0.039;     ///< ankle above the bare sole
inline constexpr double kFootLengthRatio = 0.150;      ///< Winter 0.152 H; 0.15 H = 0.24 m
inline constexpr double kHipHalfWidthRatio = 0.055;    ///< hip joint centres 0.11 H apart
inline constexpr double kShoulderHeightRatio = 0.288;  ///< shoulder 0.818 H - hip 0.530 H
/// Shoe + suit foot plate under the sole (spec: 1-2 cm).
inline constexpr double kSoleThickness_m = 0.015;

}  // namespace halemu::emu::deleva
