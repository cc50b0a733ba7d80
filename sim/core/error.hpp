#pragma once
// One kind of error for bad input: a file, a position in it, and what is wrong. The program
// prints it as the one line of CONTRACT ("cabsim: error: FILE:LINE:COL: what") and exits 2.
#include <algorithm>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace cabsim {

class InputError : public std::runtime_error {
public:
  InputError(std::string file, int line, int column, const std::string& what);
  explicit InputError(const std::string& what);  // no file: a command-line or protocol error

  const std::string& file() const { return file_; }
  int line() const { return line_; }
  int column() const { return column_; }
  const std::string& what_only() const { return what_; }

private:
  std::string file_;
  int line_ = 0;
  int column_ = 0;
  std::string what_;
};

// A failure at run time that is not the user's input (exit 1).
class RuntimeFailure : public std::runtime_error {
public:
  using std::runtime_error::runtime_error;
};

// Output the user asked for was lost (a full disk, a failing device: the log, the recording, the
// summary). The program exits with kExitOutputLost, so a script (or the school's archive job)
// tells an incomplete session's files from a good one's.
class OutputLost : public RuntimeFailure {
public:
  using RuntimeFailure::RuntimeFailure;
};
inline constexpr int kExitOutputLost = 3;

// The name of `candidates` closest to `word` by edit distance, or "" when none is close enough
// to be a plausible typo.
std::string nearest_name(const std::string& word, const auto& candidates);

// Up to `count` names of `candidates` close enough to `word` to be a plausible typo, nearest first
// (ties in the candidates' order): for errors that name several ("did you mean 'a', 'b'?").
std::vector<std::string> nearest_names(const std::string& word, const auto& candidates, std::size_t count = 3);

std::size_t edit_distance(const std::string& a, const std::string& b);

std::vector<std::string> nearest_names(const std::string& word, const auto& candidates, std::size_t count) {
  std::vector<std::pair<std::size_t, std::string>> close;
  const std::size_t limit = word.size() / 2 + 2;
  for (const auto& c : candidates) {
    const std::size_t d = edit_distance(word, std::string(c));
    if (d < limit) close.emplace_back(d, std::string(c));
  }
  std::stable_sort(close.begin(), close.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  std::vector<std::string> out;
  for (std::size_t k = 0; k < close.size() && k < count; ++k) out.push_back(close[k].second);
  return out;
}

std::string nearest_name(const std::string& word, const auto& candidates) {
  const std::vector<std::string> near = nearest_names(word, candidates, 1);
  return near.empty() ? std::string() : near.front();
}

// The one "did you mean" of the program's messages: the tail of every "unknown ... 'word'"
// message, " (did you mean 'a'?)" or with several " (did you mean 'a', 'b'?)", each name made
// printable (it may come from a user's file), or "" when `near` is empty (nothing close).
std::string did_you_mean(const std::vector<std::string>& near);
inline std::string did_you_mean(const std::string& nearest) {
  return did_you_mean(nearest.empty() ? std::vector<std::string>{} : std::vector<std::string>{nearest});
}
// The same with up to `count` of `candidates` nearest `word`.
std::string did_you_mean(const std::string& word, const auto& candidates, std::size_t count = 1) {
  return did_you_mean(nearest_names(word, candidates, count));
}
}  // namespace cabsim
