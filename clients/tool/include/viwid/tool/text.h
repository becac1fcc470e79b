// Small text helpers shared by the file readers and writers of the tool.
#pragma once

#include <string>
#include <vector>

namespace viwid::tool {

// The line without anything from `marker` on, and without trailing '\r'.
std::string StripComment(const std::string& line, char marker);
std::string Trim(const std::string& s);
std::vector<std::string> SplitWhitespace(const std::string& s);
// Splits on `sep` and trims each field (no quoting: the tool's CSV files hold
// identifiers and numbers only).
std::vector<std::string> SplitFields(const std::string& s, char sep);

// Parses the whole string as a finite double (strtod, C locale).
bool ParseFiniteDouble(const std::string& s, double* out);

// Whole file as text. Throws InputError naming the file when it can't be read.
std::string ReadFileText(const std::string& path);
// Writes text to path.tmp, then renames it over path, so readers never see a
// half-written file. Throws InputError on failure.
void WriteFileText(const std::string& path, const std::string& text);

}  // namespace viwid::tool
