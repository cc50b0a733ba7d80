#pragma once
// Text from a file or a library, made fit for the one-line error of CONTRACT (error.hpp's
// InputError): escaped, cut, in the project's words. Defined in error.cpp.
#include <cstddef>
#include <string>
#include <string_view>

namespace cabsim {

// Text taken from a file, fit to stand in a one-line message: in double quotes, control
// characters, quotes, backslashes and bytes outside printable ASCII escaped (\n, \t, \xNN, so
// no terminal escape sequence reaches the user's screen), cut to `max_chars` with the size said.
std::string quoted_text(std::string_view text, std::size_t max_chars = 64);
// The same escaping and cutting without the quotes, for text the message quotes itself ('key').
std::string printable(std::string_view text, std::size_t max_chars = 64);

// A library's exception text in the project's words: nlohmann's "[json.exception.type_error.302]
// type must be number, but is string" loses its internal tag, and the rest is made printable.
std::string library_message(std::string_view what);

}  // namespace cabsim
