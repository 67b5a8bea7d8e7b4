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

// Settings libgomp and glibc read before main(): when the user chose none, the program restarts
// itself once with them. Results do not change (only how threads wait and where memory comes
// from).
// - OpenMP threads that spin at barriers make a run many times slower when the cores are shared
//   with other work: a short spin before sleeping.
// - malloc takes blocks below 32 MiB from its heap, in transparent huge pages, and keeps what is
//   freed instead of handing it back: on virtual machines a 4 KiB page fault costs microseconds,
//   and first touching the packing, neighbour pairs and bonds was most of a 20k run's bonding
//   stage; freed blocks (the packing file's parse tree, an evaluation's arrays) are reused
//   without new faults. The solver's large arrays are mapped outside the heap
//   (core/statics/solver_buffer.hpp), so the kept heap stays small.
constexpr const char* kMallocTunables =
    "glibc.malloc.hugetlb=1:glibc.malloc.mmap_threshold=33554432:"
    "glibc.malloc.trim_threshold=4294967296";

void restart_with_runtime_settings(char** argv) {
  if (std::getenv("DEMPC_THREADS_SET")) {
    // The restarted process: glibc has read its tunables; children get the user's environment.
    if (std::getenv("DEMPC_TUNABLES_SET")) {
      unsetenv("GLIBC_TUNABLES");
      unsetenv("DEMPC_TUNABLES_SET");
    }
    return;
  }
  const bool is_threads_chosen = std::getenv("OMP_WAIT_POLICY") || std::getenv("GOMP_SPINCOUNT");
  const bool is_memory_chosen = std::getenv("GLIBC_TUNABLES") != nullptr;
  if (is_threads_chosen && is_memory_chosen) return;
  if (!is_threads_chosen) setenv("GOMP_SPINCOUNT", "2000", 1);
  if (!is_memory_chosen) {
    setenv("GLIBC_TUNABLES", kMallocTunables, 1);
    setenv("DEMPC_TUNABLES_SET", "1", 1);
  }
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
  restart_with_runtime_settings(argv);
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
