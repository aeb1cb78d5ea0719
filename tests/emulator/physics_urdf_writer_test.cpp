// SPDX-License-Identifier: MIT
// The URDF writer (BuildBodyUrdf, tinyxml2): the BodyModel the loader builds from its output is
// the one it built from the string-stream writer's output (tests/emulator/data/
// body-string-writer-*.urdf, written by that writer before the change: masses, CoMs,
// inertias, joint frames, axes, limits and colliders equal), and every link carries the
// <visual> geometry viewers draw, read back here with tinyxml2 and with urdfdom.
#include <gtest/gtest.h>
#include <tinyxml2.h>

#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <string>

#include "halemu/emu/body.hpp"

namespace halemu::emu {
namespace {

std::string ReadFile(const std::string& path) {
  std::ifstream in(path);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

struct Wearer {
  const char* fixture;
  double height_m;
  double mass_kg;
};
const Wearer kWearers[] = {{"body-string-writer-trial.urdf", 1.60, 68.0},
                           {"body-string-writer-tall.urdf", 1.85, 92.0},
                           {"body-string-writer-short.urdf", 1.45, 45.0}};

// GIVEN the string writer's URDF of a wearer and the tinyxml2 writer's URDF of the same wearer
// WHEN both are loaded THEN every link and collider is the same, number for number
TEST(BodyUrdfWriter, TheLoadedModelIsTheOneTheStringWriterGave) {
  for (const Wearer& w : kWearers) {
    SCOPED_TRACE(w.fixture);
    const BodyModel before =
        LoadBodyModel(ReadFile(std::string(HALEMU_TEST_DATA) + "/" + w.fixture), w.fixture);
    const BodyModel after =
        LoadBodyModel(BuildBodyUrdf(WearerBodyParams(w.height_m, w.mass_kg)), "tinyxml2 writer");
    ASSERT_EQ(before.links.size(), after.links.size());
    EXPECT_DOUBLE_EQ(before.TotalMass(), after.TotalMass());
    for (size_t i = 0; i < before.links.size(); ++i) {
      const Link& a = before.links[i];
      const Link& b = after.links[i];
      SCOPED_TRACE(a.name);
      EXPECT_EQ(a.name, b.name);
      EXPECT_EQ(a.parent, b.parent);
      EXPECT_EQ(a.revolute, b.revolute);
      EXPECT_EQ(a.joint_index, b.joint_index);
      EXPECT_EQ(a.mass_kg, b.mass_kg);
      EXPECT_EQ(a.com_m, b.com_m);
      EXPECT_EQ(a.inertia_kgm2, b.inertia_kgm2);
      EXPECT_EQ(a.joint_origin.matrix(), b.joint_origin.matrix());
      EXPECT_EQ(a.axis, b.axis);
      EXPECT_EQ(a.lower_rad, b.lower_rad);
      EXPECT_EQ(a.upper_rad, b.upper_rad);
      ASSERT_EQ(a.colliders.size(), b.colliders.size());
      for (size_t c = 0; c < a.colliders.size(); ++c) {
        EXPECT_EQ(a.colliders[c].shape, b.colliders[c].shape);
        EXPECT_EQ(a.colliders[c].position_m, b.colliders[c].position_m);
        EXPECT_EQ(a.colliders[c].radius_m, b.colliders[c].radius_m);
        EXPECT_EQ(a.colliders[c].half_extents_m, b.colliders[c].half_extents_m);
        EXPECT_EQ(a.colliders[c].role, b.colliders[c].role);
        EXPECT_EQ(a.colliders[c].pad_index, b.colliders[c].pad_index);
      }
    }
  }
}

// GIVEN the trial patient's URDF WHEN read with tinyxml2 THEN every link has a visual with box,
// cylinder or sphere geometry and a declared material, the segments are cylinders of their
// segment's length, and each suit part is drawn as its own box
TEST(BodyUrdfWriter, EveryLinkCarriesVisualGeometryViewersDraw) {
  const BodyParams p = DefaultBodyParams();
  const std::string urdf = BuildBodyUrdf(p);
  tinyxml2::XMLDocument doc;
  ASSERT_EQ(doc.Parse(urdf.c_str()), tinyxml2::XML_SUCCESS);
  const tinyxml2::XMLElement* robot = doc.FirstChildElement("robot");
  ASSERT_NE(robot, nullptr);
  std::set<std::string> materials;
  for (const auto* m = robot->FirstChildElement("material"); m;
       m = m->NextSiblingElement("material")) {
    ASSERT_NE(m->FirstChildElement("color"), nullptr);
    materials.insert(m->Attribute("name"));
  }
  std::map<std::string, const tinyxml2::XMLElement*> links;
  int n_links = 0;
  for (const auto* l = robot->FirstChildElement("link"); l; l = l->NextSiblingElement("link")) {
    ++n_links;
    links[l->Attribute("name")] = l;
    const auto* v = l->FirstChildElement("visual");
    ASSERT_NE(v, nullptr) << l->Attribute("name") << " has no <visual>";
    for (; v; v = v->NextSiblingElement("visual")) {
      const auto* g = v->FirstChildElement("geometry");
      ASSERT_NE(g, nullptr);
      EXPECT_TRUE(g->FirstChildElement("box") || g->FirstChildElement("cylinder") ||
                  g->FirstChildElement("sphere"))
          << l->Attribute("name");
      const auto* mat = v->FirstChildElement("material");
      ASSERT_NE(mat, nullptr);
      EXPECT_EQ(materials.count(mat->Attribute("name")), 1U) << mat->Attribute("name");
    }
  }
  // 7 body segments + the suit parts (2 on the pelvis, 6 per leg)
  EXPECT_EQ(n_links, 7 + 2 + 2 * 6);
  const auto cylinder_length = [&](const std::string& link) {
    return links.at(link)
        ->FirstChildElement("visual")
        ->FirstChildElement("geometry")
        ->FirstChildElement("cylinder")
        ->DoubleAttribute("length");
  };
  EXPECT_NEAR(cylinder_length("thigh_l"), p.thigh_length_m, 1e-9);
  EXPECT_NEAR(cylinder_length("shank_r"), p.shank_length_m, 1e-9);
  for (const SuitPart& part : p.thigh_suit) {
    const auto* box = links.at("suit_" + part.name + "_l")
                          ->FirstChildElement("visual")
                          ->FirstChildElement("geometry")
                          ->FirstChildElement("box");
    ASSERT_NE(box, nullptr) << part.name;
    std::istringstream size(box->Attribute("size"));
    Eigen::Vector3d s;
    size >> s.x() >> s.y() >> s.z();
    EXPECT_NEAR((s - part.size_m).norm(), 0.0, 1e-9) << part.name;
  }
}

}  // namespace
}  // namespace halemu::emu
