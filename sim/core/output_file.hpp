#pragma once
// Files a session writes piece by piece and means to keep (the log, the recording): every write,
// flush and close is checked, so a full disk or a failing device is an error named at once
// ("FILE: cannot write the recording: No space left on device") instead of data lost in silence.
// (A file written whole, the summary: write_text_file_checked, sim/core/text_file.hpp.)
#include <cstdio>
#include <filesystem>
#include <string>
#include <string_view>

#include "sim/core/error.hpp"

namespace cabsim {

// A file written piece by piece while a session runs. The first failure is kept (error()) and
// what comes after it is dropped, so the file holds an intact prefix (a recording's chunks up to
// the failure still replay) rather than data with holes in it.
class CheckedFile {
public:
  // Creates (truncates) the file; InputError "FILE: cannot create the <what>" when it cannot.
  CheckedFile(const std::filesystem::path& file, std::string what);
  ~CheckedFile();
  CheckedFile(const CheckedFile&) = delete;
  CheckedFile& operator=(const CheckedFile&) = delete;

  bool write(std::string_view bytes);
  bool flush();  // into the operating system's hands: a killed process no longer loses it
  bool close();  // flushes; a later write fails
  bool ok() const { return error_.empty(); }
  // "FILE: cannot write the <what>: <reason>", "" while ok().
  const std::string& error() const { return error_; }

private:
  bool fail(int error_number);
  std::filesystem::path path_;
  std::string what_;
  std::FILE* file_ = nullptr;
  std::string error_;
};

}  // namespace cabsim
