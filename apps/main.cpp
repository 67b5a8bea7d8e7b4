// dempc: one program, one subcommand per job; each subcommand wires the libraries together.
// SPDX-License-Identifier: MIT
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <cstdlib>
#include <iostream>

#include "apps/commands.hpp"
#include "apps/range_check.hpp"
#include "core/error.hpp"
#include "farm/rank_farm.hpp"

namespace {

// OpenMP threads that spin at barriers make a run many times slower when the cores are shared
// with other work. libgomp reads its settings before main(), so when the user chose none the
// program restarts itself once with a short spin before sleeping.
void prefer_polite_threads(char** argv) {
  if (std::getenv("OMP_WAIT_POLICY") || std::getenv("GOMP_SPINCOUNT") ||
      std::getenv("DEMPC_THREADS_SET")) {
    return;
  }
  setenv("GOMP_SPINCOUNT", "2000", 1);
  setenv("DEMPC_THREADS_SET", "1", 1);
  execv("/proc/self/exe", argv);  // returns only on failure: then carry on as we are
}

// Reports an error and gives the exit code. With several MPI ranks the job ends with it (see
// farm::end_with_error): nothing is half-written, as results are written atomically by rank 0
// and cache entries in transactions.
int fail(const std::exception& e, int code) {
  if (dem::farm::size() > 1) std::cerr << "rank " << dem::farm::rank() << ": ";
  std::cerr << "error: " << e.what() << "\n";
  dem::farm::end_with_error(code);
  return code;
}

}  // namespace

int main(int argc, char** argv) {
  prefer_polite_threads(argv);
  const dem::farm::Session session(argc, argv);  // mpirun -n K: the job's ranks
  CLI::App app{"dempc: DEM periodic-cell homogenization and calibration of bonded-particle models"};
  app.require_subcommand(1);
  app.set_version_flag("--version", DEM_VERSION);
  dem::app::add_run_command(app);
  dem::app::add_bench_command(app);
  dem::app::add_pack_command(app);
  dem::app::add_homogenize_command(app);
  dem::app::add_sweep_command(app);
  dem::app::add_calibrate_command(app);
  dem::app::add_batch_command(app);
  dem::app::add_surrogate_command(app);
  dem::app::add_table_command(app);
  dem::app::add_export_command(app);
  dem::app::add_continuum_command(app);
  // CLI11 reads an unknown first word as a stray argument and says only that a subcommand is
  // required: name the word and the subcommand it was probably meant to be.
  const std::string word = argc > 1 ? argv[1] : "";
  const std::string near = dem::app::closest_subcommand(app, word);
  if (!word.empty() && word[0] != '-' && near != word) {
    std::cerr << "error: \"" << word << "\" is not a dempc subcommand"
              << (near.empty() ? std::string() : "; did you mean \"" + near + "\"?")
              << " (dempc --help lists them)\n";
    return 2;
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  } catch (const dem::InputError& e) {
    return fail(e, 2);
  } catch (const dem::NumericalError& e) {
    return fail(e, 3);
  } catch (const std::exception& e) {
    return fail(e, 1);
  }
  return 0;
}
