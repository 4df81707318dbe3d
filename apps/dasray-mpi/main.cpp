// dasray-mpi: `dasray render` over MPI, one brick of the volume per rank (sort-last).
// Rank 0's command line is broadcast and every rank parses that same text, so the ranks cannot
// disagree on an option. Exit codes as dasray: 0 ok, 1 runtime error, 2 usage error.
#include <mpi.h>

#include <cstdio>
#include <exception>
#include <string>
#include <vector>

#include "render_command.h"
#include "dasray/error.h"
#include "distributed_render.h"
#include "mpi_util.h"
#include "render_job.h"

namespace {

int run(std::vector<std::string> args) {
  const dasray::mpi::World w = dasray::mpi::world();
  CLI::App app{"dasray-mpi: data-parallel sort-last volume rendering over MPI"};
  app.require_subcommand(1);
  dasray::cli::Action action;
  dasray::mpi::MpiOptions options;
  dasray::cli::add_render_command(app, action,
                                  [&options](const dasray::cli::RenderJob& job) {
                                    return dasray::mpi::run_distributed_render(job, options);
                                  });
  app.get_subcommand("render")
      ->add_option("--composite", options.composite,
                   "direct (direct send, the default) or oracle (plain MPI collectives; for tests)")
      ->check(CLI::IsMember({"direct", "oracle"}));
  std::vector<char*> argv;
  for (std::string& a : args) argv.push_back(a.data());
  try {
    app.parse(int(argv.size()), argv.data());
  } catch (const CLI::CallForHelp& e) {
    return w.rank == 0 ? app.exit(e) : 0;
  } catch (const CLI::CallForAllHelp& e) {
    return w.rank == 0 ? app.exit(e) : 0;
  } catch (const CLI::ParseError& e) {
    if (w.rank == 0) std::fprintf(stderr, "dasray-mpi: %s (see --help)\n", e.what());
    return 2;
  }
  // Errors before the ranks split the work (option checks) are the same on every rank.
  try {
    return action ? action() : 2;
  } catch (const dasray::Error& e) {
    if (w.rank == 0) std::fprintf(stderr, "dasray-mpi: %s\n", e.what());
    return e.kind() == dasray::ErrorKind::argument ? 2 : 1;
  } catch (const std::exception& e) {
    if (w.rank == 0) std::fprintf(stderr, "dasray-mpi: %s\n", e.what());
    return 1;
  }
}

}  // namespace

int main(int argc, char** argv) {
  MPI_Init(&argc, &argv);
  std::vector<std::string> args(argv, argv + argc);
  // Everyone parses rank 0's command line.
  long long count = static_cast<long long>(args.size());
  MPI_Bcast(&count, 1, MPI_LONG_LONG, 0, MPI_COMM_WORLD);
  args.resize(static_cast<std::size_t>(count));
  for (std::string& a : args) a = dasray::mpi::broadcast_string(a);
  const int rc = run(args);
  MPI_Finalize();
  return rc;
}
