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

}  // namespace cabsim
