#pragma once
// What every room's subcommands share: parsing CONTRACT's small command-line forms. Rooms add
// their subcommands to the one `cabsim` app through a register_*_commands(CLI::App&) function;
// a subcommand's callback throws InputError for bad usage or input (exit 2) and RuntimeFailure
// for a failure at run time (exit 1); main() turns either into CONTRACT's one error line.
#include <string>
#include <vector>

namespace cabsim {

// "1.5,2,3" -> {1.5, 2, 3}; throws InputError naming `what` when a field is not a finite number
// or the count differs from `count` (when count > 0).
std::vector<double> parse_number_list(const std::string& text, std::size_t count, const std::string& what);

// "peer/*,traffic/*" -> {"peer/*", "traffic/*"}: shell-style globs, one per comma. An empty
// pattern or one with a control byte is an InputError naming `what` (the option).
std::vector<std::string> parse_pattern_list(const std::string& text, const std::string& what);

// A person's name as the trainee's reports and stations show it: 1 to 64 characters of valid
// UTF-8 without control characters; anything else is an InputError naming `what` and the rule.
std::string checked_person_name(const std::string& text, const std::string& what);

}  // namespace cabsim
