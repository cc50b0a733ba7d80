#include "sim/core/output_file.hpp"

#include <cerrno>
#include <cstring>

namespace cabsim {

namespace {
std::string write_error(const std::filesystem::path& file, std::string_view what, int error_number) {
  return file.string() + ": cannot write the " + std::string(what) + ": " +
         (error_number != 0 ? std::strerror(error_number) : "write failed");
}
}  // namespace

CheckedFile::CheckedFile(const std::filesystem::path& file, std::string what) : path_(file), what_(std::move(what)) {
  file_ = std::fopen(file.c_str(), "wb");
  if (!file_) throw InputError(file.string(), 0, 0, "cannot create the " + what_ + " (" + std::strerror(errno) + ")");
}

CheckedFile::~CheckedFile() {
  if (file_) std::fclose(file_);
}

bool CheckedFile::fail(int error_number) {
  if (error_.empty()) error_ = write_error(path_, what_, error_number);
  return false;
}

bool CheckedFile::write(std::string_view bytes) {
  if (!ok()) return false;
  if (!file_) return fail(EBADF);
  errno = 0;
  if (std::fwrite(bytes.data(), 1, bytes.size(), file_) != bytes.size()) return fail(errno);
  return true;
}

bool CheckedFile::flush() {
  if (!ok() || !file_) return ok();
  errno = 0;
  if (std::fflush(file_) != 0) return fail(errno);
  return true;
}

bool CheckedFile::close() {
  if (!file_) return ok();
  std::FILE* f = file_;
  file_ = nullptr;
  errno = 0;
  const bool flushed = ok() && std::fflush(f) == 0;
  const int flush_errno = errno;
  errno = 0;
  const bool closed = std::fclose(f) == 0;
  if (!flushed && ok()) return fail(flush_errno);
  if (!closed) return fail(errno);
  return ok();
}

}  // namespace cabsim
