// SPDX-License-Identifier: MIT
// The parameter file: strict YAML over fw::Params (unknown key, wrong type, array length,
// range -> messages naming file, line, key and the allowed range), the --print-config round
// trip, and a check that the field table lists every member declared in params.hpp.
#include <gtest/gtest.h>

#include <cstring>
#include <fstream>
#include <regex>
#include <set>
#include <sstream>
#include <string>

#include "halemu/fw/app/params_file.hpp"

namespace halemu::fw {
namespace {

bool Parse(const std::string& text, Params* p, std::string* error) {
  *p = DefaultParams();
  return ParseParamsYaml(text, "fw.yaml", p, error);
}

// every field's bytes equal
bool SameParams(const Params& a, const Params& b, std::string* diff) {
  for (size_t i = 0; i < ParamFieldCount(); ++i) {
    const ParamField& f = ParamFields()[i];
    const size_t size = f.type == ParamType::kFloatArray ? f.count * sizeof(float)
                        : f.type == ParamType::kFloat    ? sizeof(float)
                        : f.type == ParamType::kUint32   ? sizeof(uint32_t)
                        : f.type == ParamType::kUint16   ? sizeof(uint16_t)
                                                         : 1;
    if (std::memcmp(reinterpret_cast<const char*>(&a) + f.offset,
                    reinterpret_cast<const char*>(&b) + f.offset, size) != 0) {
      *diff = f.name;
      return false;
    }
  }
  return true;
}

TEST(ParamsFile, FieldTableListsEveryMemberDeclaredInParamsHpp) {
  // the header as the core engineer wrote it: members of struct Params, comments removed
  std::ifstream in(HALEMU_PARAMS_HEADER);
  ASSERT_TRUE(in) << HALEMU_PARAMS_HEADER;
  std::stringstream ss;
  ss << in.rdbuf();
  std::string text = ss.str();
  const size_t begin = text.find("struct Params {");
  ASSERT_NE(begin, std::string::npos);
  const size_t end = text.find("\n};", begin);
  ASSERT_NE(end, std::string::npos);
  std::string body = text.substr(begin + 15, end - begin - 15);
  body = std::regex_replace(body, std::regex("//[^\n]*"), "");
  const std::regex member(
      R"((?:^|\n)[ \t]*((?:std::)?[A-Za-z_][\w:]*(?:<[^>]*>)?)[ \t]+([A-Za-z_]\w*)[ \t]*(?:=|\{|;))");
  std::set<std::string> declared;
  for (auto it = std::sregex_iterator(body.begin(), body.end(), member);
       it != std::sregex_iterator(); ++it) {
    const std::string type = (*it)[1];
    const std::string name = (*it)[2];
    declared.insert(name);
    const ParamField* f = FindParamField(name);
    ASSERT_NE(f, nullptr) << "fw::Params::" << name << " (" << type
                          << ") is missing from the field table in "
                             "firmware/app/src/params_file.cpp";
    // the table's type agrees with the declaration
    if (type.rfind("std::array<float", 0) == 0) {
      EXPECT_EQ(f->type, ParamType::kFloatArray) << name;
    } else if (type == "float") {
      EXPECT_EQ(f->type, ParamType::kFloat) << name;
    } else if (type == "uint32_t") {
      EXPECT_EQ(f->type, ParamType::kUint32) << name;
    } else if (type == "uint16_t") {
      EXPECT_EQ(f->type, ParamType::kUint16) << name;
    } else if (type == "bool") {
      EXPECT_EQ(f->type, ParamType::kBool) << name;
    } else if (type == "LoadShareRule") {
      EXPECT_EQ(f->type, ParamType::kLoadShareRule) << name;
    } else {
      ADD_FAILURE() << name << ": type " << type << " has no parameter-file support yet";
    }
  }
  // sanity of the regex itself: the header has ~100 members, among them these
  EXPECT_GT(declared.size(), 90U);
  EXPECT_EQ(declared.count("joint_speed_cutoff_Hz"), 1U);
  EXPECT_EQ(declared.count("pad_x_m"), 1U);
  EXPECT_EQ(declared.size(), ParamFieldCount()) << "the table has fields the header does not";
}

TEST(ParamsFile, EmptyFileKeepsEveryDefault) {
  Params p;
  std::string error;
  ASSERT_TRUE(Parse("", &p, &error)) << error;
  std::string diff;
  EXPECT_TRUE(SameParams(p, DefaultParams(), &diff)) << diff;
  ASSERT_TRUE(Parse("# only a comment\n", &p, &error)) << error;
}

TEST(ParamsFile, KeysSetTheirFieldsAndOthersKeepDefaults) {
  Params p;
  std::string error;
  ASSERT_TRUE(
      Parse("shank_mass_kg: 7.5\n"
            "start_debounce_us: 350000\n"
            "pot_counts_min: 20\n"
            "airbag_check: false\n"
            "load_share_rule: half\n"
            "pad_x_m: [0.17, 0.12, -0.04, 0.17, 0.12, -0.04]\n",
            &p, &error))
      << error;
  EXPECT_EQ(p.shank_mass_kg, 7.5F);
  EXPECT_EQ(p.start_debounce_us, 350000U);
  EXPECT_EQ(p.pot_counts_min, 20);
  EXPECT_FALSE(p.airbag_check);
  EXPECT_EQ(p.load_share_rule, LoadShareRule::kHalf);
  EXPECT_EQ(p.pad_x_m[2], -0.04F);
  EXPECT_EQ(p.thigh_mass_kg, DefaultParams().thigh_mass_kg);
}

TEST(ParamsFile, UnknownKeyNamesFileLineColumnAndTheNearestName) {
  Params p;
  std::string error;
  EXPECT_FALSE(Parse("shank_mass_kg: 7\nthigh_mas_kg: 6\n", &p, &error));
  EXPECT_EQ(error.rfind("fw.yaml:2:1: thigh_mas_kg: unknown key (allowed:", 0), 0U) << error;
  EXPECT_NE(error.find("did you mean 'thigh_mass_kg'?"), std::string::npos) << error;
  // nothing applied on failure
  EXPECT_EQ(p.shank_mass_kg, DefaultParams().shank_mass_kg);
}

TEST(ParamsFile, WrongTypesAreRejectedWithTheExpectedType) {
  Params p;
  std::string error;
  EXPECT_FALSE(Parse("shank_mass_kg: heavy\n", &p, &error));
  EXPECT_EQ(error, "fw.yaml:1:16: shank_mass_kg: expected a finite number (float), got 'heavy'");
  EXPECT_FALSE(Parse("shank_mass_kg: \"7\"\n", &p, &error));  // quoted: a string
  EXPECT_NE(error.find("shank_mass_kg: expected a finite number"), std::string::npos) << error;
  EXPECT_FALSE(Parse("shank_mass_kg: .inf\n", &p, &error));
  EXPECT_NE(error.find("expected a finite number"), std::string::npos) << error;
  EXPECT_FALSE(Parse("\n\nunit_timeout_us: -5\n", &p, &error));
  EXPECT_EQ(error,
            "fw.yaml:3:18: unit_timeout_us: expected an integer in [0, 4294967295], got '-5'");
  EXPECT_FALSE(Parse("unit_timeout_us: 5.5\n", &p, &error));
  EXPECT_NE(error.find("expected an integer"), std::string::npos) << error;
  EXPECT_FALSE(Parse("pot_counts_max: 70000\n", &p, &error));
  EXPECT_EQ(error, "fw.yaml:1:17: pot_counts_max: expected an integer in [0, 65535], got '70000'");
  EXPECT_FALSE(Parse("airbag_check: maybe\n", &p, &error));
  EXPECT_EQ(error, "fw.yaml:1:15: airbag_check: expected true or false, got 'maybe'");
  EXPECT_FALSE(Parse("load_share_rule: average\n", &p, &error));
  EXPECT_EQ(error, "fw.yaml:1:18: load_share_rule: expected one of: half, measured, got 'average'");
  EXPECT_FALSE(Parse("shank_mass_kg: [1, 2]\n", &p, &error));
  EXPECT_NE(error.find("got a sequence"), std::string::npos) << error;
  EXPECT_FALSE(Parse("pad_x_m: 0.1\n", &p, &error));
  EXPECT_EQ(error, "fw.yaml:1:10: pad_x_m: expected a sequence of 6 numbers, got '0.1'");
}

TEST(ParamsFile, ArrayOfTheWrongLengthNamesTheRequiredLength) {
  Params p;
  std::string error;
  EXPECT_FALSE(Parse("joint_min_rad: [-0.3, -0.1]\n", &p, &error));
  EXPECT_EQ(error,
            "fw.yaml:1:16: joint_min_rad: expected a sequence of 3 numbers, got 2 "
            "(allowed: exactly 3 elements)");
  EXPECT_FALSE(Parse("joint_min_rad:\n  - -0.3\n  - x\n  - 0\n", &p, &error));
  EXPECT_EQ(error, "fw.yaml:3:5: joint_min_rad[1]: expected a finite number (float), got 'x'");
}

TEST(ParamsFile, OutOfRangeNamesFieldElementValueAndAllowedRange) {
  Params p;
  std::string error;
  // control_period_us is allowed [250, 10000] (params.hpp)
  EXPECT_FALSE(Parse("shank_mass_kg: 7\ncontrol_period_us: 100\n", &p, &error));
  EXPECT_EQ(error, "fw.yaml:2:1: control_period_us: value 100 out of range (allowed [250, 10000])");
  // an array element: the message points at the element
  EXPECT_FALSE(Parse("pad_x_m: [0.18, 0.13, -0.05, 0.18, 0.13, -0.5]\n", &p, &error));
  EXPECT_EQ(error.rfind("fw.yaml:1:42: pad_x_m[5]: value -0.5 ", 0), 0U) << error;
  EXPECT_NE(error.find("(allowed [-0.15, 0.3])"), std::string::npos) << error;
}

TEST(ParamsFile, DefaultMadeInvalidByAnotherKeyIsNamedAsADefault) {
  Params p;
  std::string error;
  // unit_timeout_us (default 5000) must be at least two periods (params.cpp)
  EXPECT_FALSE(Parse("control_period_us: 4000\n", &p, &error));
  EXPECT_EQ(error,
            "fw.yaml: unit_timeout_us: default value 5000 out of range (allowed "
            "[8000, 50000]); the key is not in the file, another key makes its default "
            "invalid");
}

TEST(ParamsFile, DuplicateKeyIsAnError) {
  Params p;
  std::string error;
  EXPECT_FALSE(Parse("hat_mass_kg: 40\nhat_mass_kg: 50\n", &p, &error));
  EXPECT_EQ(error.rfind("fw.yaml:2:1: hat_mass_kg: duplicate key", 0), 0U) << error;
}

TEST(ParamsFile, SyntaxErrorAndNonMapTopLevelAreNamed) {
  Params p;
  std::string error;
  EXPECT_FALSE(Parse("shank_mass_kg: [1, 2\n", &p, &error));
  EXPECT_EQ(error.rfind("fw.yaml:", 0), 0U) << error;
  EXPECT_NE(error.find("YAML syntax error"), std::string::npos) << error;
  EXPECT_FALSE(Parse("- 1\n- 2\n", &p, &error));
  EXPECT_NE(error.find("<top level>: expected a map"), std::string::npos) << error;
}

TEST(ParamsFile, MissingFileNamesThePath) {
  Params p = DefaultParams();
  std::string error;
  EXPECT_FALSE(LoadParamsFile("/nonexistent/fw.yaml", &p, &error));
  EXPECT_EQ(error.rfind("/nonexistent/fw.yaml: cannot open", 0), 0U) << error;
}

TEST(ParamsFile, AFolderIsNotAnEmptyFile) {
  // a folder opens like a file and reads as nothing: it must not load as "all defaults"
  Params p = DefaultParams();
  std::string error;
  EXPECT_FALSE(LoadParamsFile("/tmp", &p, &error));
  EXPECT_EQ(error, "/tmp: cannot read the parameter file: it is a directory");
}

TEST(ParamsFile, PrintedConfigReadsBackBitForBit) {
  // defaults, and a set with awkward values (many digits, negative, a changed enum / bool)
  Params changed = DefaultParams();
  changed.shank_mass_kg = 6.6234567F;
  changed.pad_x_m[5] = -0.0512345F;
  changed.hip_kp_Nm_per_rad[1] = 97.123456F;
  changed.load_share_rule = LoadShareRule::kHalf;
  changed.airbag_check = false;
  changed.pot_counts_min = 17;
  changed.deadline_max_us = 2999;
  ASSERT_EQ(ValidateParams(changed).status, ParamStatus::kOk);
  for (const Params& original : {DefaultParams(), changed}) {
    const std::string text = FormatParamsYaml(original);
    Params back;
    std::string error;
    ASSERT_TRUE(Parse(text, &back, &error)) << error << "\n" << text;
    std::string diff;
    EXPECT_TRUE(SameParams(back, original, &diff)) << diff;
    EXPECT_EQ(FormatParamsYaml(back), text);
  }
  // every field appears once as a key
  const std::string text = FormatParamsYaml(DefaultParams());
  for (size_t i = 0; i < ParamFieldCount(); ++i) {
    EXPECT_NE(text.find(std::string("\n") + ParamFields()[i].name + ": "), std::string::npos)
        << ParamFields()[i].name;
  }
}

}  // namespace
}  // namespace halemu::fw
