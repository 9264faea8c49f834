#pragma once
// The `run`, `check` and `keys` subcommands.
#include "apps/cli.hpp"

namespace softsand::app {
int check_case(const Options& o);
int run_case(const Options& o, int threads);
int print_keys(const Options& o);
}  // namespace softsand::app
