// SPDX-License-Identifier: MIT
// A batch as a JUnit test suite (batch.hpp): one <testcase> per run, so a CI system shows a
// campaign like its unit tests.
#include <cstdio>
#include <fstream>
#include <sstream>

#include "halemu/emu/app/batch.hpp"

namespace halemu::emu::batch {

namespace {

// XML attribute / text: the five entities, control characters other than tab and newline
// dropped (XML 1.0 cannot carry them)
std::string Xml(const std::string& s) {
  std::string out;
  out.reserve(s.size());
  for (char c : s) {
    switch (c) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      case '\'':
        out += "&apos;";
        break;
      default:
        if (static_cast<unsigned char>(c) >= 0x20 || c == '\n' || c == '\t') out += c;
    }
  }
  return out;
}

std::string Seconds(double s) {
  char text[32];
  std::snprintf(text, sizeof text, "%.3f", s);
  return text;
}

}  // namespace

std::string JUnitXml(const std::string& suite, const std::vector<JUnitCase>& cases) {
  int failures = 0, errors = 0;
  double time_s = 0.0;
  for (const JUnitCase& c : cases) {
    failures += c.result == JUnitCase::Result::kFailure ? 1 : 0;
    errors += c.result == JUnitCase::Result::kError ? 1 : 0;
    time_s += c.time_s;
  }
  std::ostringstream x;
  const std::string counts = " tests=\"" + std::to_string(cases.size()) + "\" failures=\"" +
                             std::to_string(failures) + "\" errors=\"" + std::to_string(errors) +
                             "\" time=\"" + Seconds(time_s) + "\"";
  x << "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<testsuites name=\"" << Xml(suite) << "\""
    << counts << ">\n  <testsuite name=\"" << Xml(suite) << "\"" << counts << " skipped=\"0\">\n";
  for (const JUnitCase& c : cases) {
    x << "    <testcase name=\"" << Xml(c.name) << "\" classname=\"" << Xml(c.classname)
      << "\" time=\"" << Seconds(c.time_s) << "\"";
    if (c.result == JUnitCase::Result::kPass) {
      x << "/>\n";
      continue;
    }
    const char* tag = c.result == JUnitCase::Result::kFailure ? "failure" : "error";
    x << ">\n      <" << tag << " message=\"" << Xml(c.message) << "\" type=\"" << tag << "\">"
      << Xml(c.text) << "</" << tag << ">\n    </testcase>\n";
  }
  x << "  </testsuite>\n</testsuites>\n";
  return x.str();
}

bool WriteJUnit(const std::string& path, const std::string& suite,
                const std::vector<JUnitCase>& cases) {
  const std::string part = path + ".part";
  {
    std::ofstream out(part);
    out << JUnitXml(suite, cases);
    if (!out) return false;
  }
  return std::rename(part.c_str(), path.c_str()) == 0;
}

}  // namespace halemu::emu::batch
