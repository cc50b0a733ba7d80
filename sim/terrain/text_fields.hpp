#pragma once
// Small text helpers the line-based importers (OpenCRG, Adams RDF, the road survey CSV) share.
#include <string>

namespace cabsim::terrain {

// `s` without leading and trailing blanks (spaces, tabs, the CR of a CRLF file).
inline std::string trim(const std::string& s) {
  const auto b = s.find_first_not_of(" \t\r");
  if (b == std::string::npos) return "";
  return s.substr(b, s.find_last_not_of(" \t\r") - b + 1);
}

}  // namespace cabsim::terrain
