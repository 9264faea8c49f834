// softsand: command line entry point. Parses the command line, sets the thread count and
// maps every error category to its documented exit code.
#include "apps/bench.hpp"
#include "apps/cli.hpp"
#include "apps/export.hpp"
#include "apps/runner.hpp"
#include "apps/sweep.hpp"
#include "apps/verify.hpp"
#include "apps/version.hpp"
#include "core/error.hpp"
#include "core/log.hpp"

#include <tbb/global_control.h>
#include <tbb/info.h>

#include <cstdio>
#include <exception>
#include <memory>

using namespace softsand;

namespace {

int dispatch(const app::Options& o) {
  if (o.command == "help") {
    std::fputs(app::help_text(o.positional.empty() ? "" : o.positional[0]).c_str(), stdout);
    return 0;
  }
  if (o.command == "version") {
    std::printf("softsand %s (commit %s)\n", app::version_string(), app::git_commit());
    return 0;
  }
  // --threads sets the TBB arena for everything that follows; default: all cores.
  const int threads = o.threads > 0 ? o.threads : tbb::info::default_concurrency();
  tbb::global_control limit(tbb::global_control::max_allowed_parallelism, static_cast<std::size_t>(threads));
  if (o.command == "check") return app::check_case(o);
  if (o.command == "run") return app::run_case(o, threads);
  if (o.command == "keys") return app::print_keys(o);
  if (o.command == "sweep") return app::run_sweep(o, threads);
  if (o.command == "verify") return app::run_verify(o, threads);
  if (o.command == "bench") return app::run_bench(o);
  if (o.command == "export") return app::export_checkpoint(o);
  return 2;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    return dispatch(app::parse_command_line(argc, argv));
  } catch (const InputError& e) {
    Log::get().end_progress();
    std::fprintf(stderr, "error: %s\n", e.what());
    return static_cast<int>(ExitCode::invalid_input);
  } catch (const InstabilityError& e) {
    Log::get().end_progress();
    std::fprintf(stderr, "numerical instability: %s\n", e.what());
    return static_cast<int>(ExitCode::instability);
  } catch (const IoError& e) {
    Log::get().end_progress();
    std::fprintf(stderr, "I/O error: %s\n", e.what());
    return static_cast<int>(ExitCode::io_failure);
  } catch (const std::bad_alloc&) {
    std::fprintf(stderr, "error: out of memory; reduce the number of grains or the lattice size\n");
    return static_cast<int>(ExitCode::invalid_input);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "internal error (please report): %s\n", e.what());
    return 1;
  }
}
