// The farm over MPI ranks: items shared round-robin, results gathered by rank 0 and broadcast.
// SPDX-License-Identifier: MIT
#include <mpi.h>
#include <sched.h>
#include <unistd.h>

#include <climits>
#include <csignal>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <stdexcept>

#include "core/error.hpp"
#include "core/parallel.hpp"
#include "farm/rank_farm.hpp"
#include "farm/session_end.hpp"

namespace dem::farm {
namespace {

bool is_initialised = false;
bool is_ended = false;  // this rank has met the others at the end of the job
int this_rank = 0;
int rank_count = 1;

// Started by mpirun or srun: the launchers' environment. A plain `dempc ...` of an MPI build
// stays a one-process run that never initialises MPI.
bool is_launched_by_mpi() {
  for (const char* name : {"OMPI_COMM_WORLD_SIZE", "PMIX_RANK", "PMI_RANK", "PMI_SIZE"}) {
    if (std::getenv(name)) return true;
  }
  return false;
}

int checked_int(std::size_t n) {
  if (n > static_cast<std::size_t>(INT_MAX)) {
    throw std::runtime_error("farm: a message of " + std::to_string(n) + " bytes is over 2 GiB");
  }
  return static_cast<int>(n);
}

void append_block(std::string& out, const std::string& bytes) {
  const std::uint64_t n = bytes.size();
  out.append(reinterpret_cast<const char*>(&n), sizeof n);
  out += bytes;
}

std::vector<std::string> split_blocks(const std::string& in, std::size_t& at, std::size_t count) {
  std::vector<std::string> blocks;
  for (std::size_t k = 0; k < count; ++k) {
    std::uint64_t n = 0;
    std::memcpy(&n, in.data() + at, sizeof n);
    at += sizeof n;
    blocks.push_back(in.substr(at, n));
    at += n;
  }
  return blocks;
}

// Every rank's `block` on rank 0, in rank order (empty elsewhere).
std::vector<std::string> gather(const std::string& block) {
  const int length = checked_int(block.size());
  std::vector<int> lengths(static_cast<std::size_t>(rank_count)), offsets(lengths.size());
  MPI_Gather(&length, 1, MPI_INT, lengths.data(), 1, MPI_INT, 0, MPI_COMM_WORLD);
  std::size_t total = 0;
  for (std::size_t r = 0; r < lengths.size(); ++r) {
    offsets[r] = checked_int(total);
    total += static_cast<std::size_t>(lengths[r]);
  }
  std::string all(this_rank == 0 ? total : 0, '\0');
  MPI_Gatherv(block.data(), length, MPI_CHAR, all.data(), lengths.data(), offsets.data(), MPI_CHAR,
              0, MPI_COMM_WORLD);
  std::vector<std::string> blocks;
  if (this_rank == 0) {
    for (std::size_t r = 0; r < lengths.size(); ++r) {
      blocks.push_back(
          all.substr(static_cast<std::size_t>(offsets[r]), static_cast<std::size_t>(lengths[r])));
    }
  }
  return blocks;
}

// Test hook of the MPI build: DEMPC_FARM_KILL_RANK=r makes rank r die (SIGKILL, no clean-up)
// once it has computed its first share, as a lost node would.
void die_if_told() {
  const char* victim = std::getenv("DEMPC_FARM_KILL_RANK");
  if (victim && std::atoi(victim) == this_rank) {
    std::fprintf(stderr, "rank %d: killed by DEMPC_FARM_KILL_RANK\n", this_rank);
    std::raise(SIGKILL);
  }
}

// Error kinds carried in a share's first byte.
constexpr char kOk = 'R', kInput = 'I', kNumerical = 'N', kOther = 'O';

[[noreturn]] void rethrow(char kind, const std::string& message) {
  if (kind == kInput) throw InputError(message);
  if (kind == kNumerical) throw NumericalError(message);
  throw std::runtime_error(message);
}

// mpirun binds each rank to one core by default (Open MPI up to 2 ranks): a rank's OpenMP
// threads then share that core, or, with OMP_NUM_THREADS unset, the rank runs one thread while
// the node's other cores idle (`mpirun -n 1` ran a 20k surrogate build at half speed). Results
// do not change; the rank says so once.
void warn_about_binding() {
  cpu_set_t mask;
  if (sched_getaffinity(0, sizeof mask, &mask) != 0) return;
  const int cores = CPU_COUNT(&mask);
  const long online = sysconf(_SC_NPROCESSORS_ONLN);
  MPI_Comm node;
  MPI_Comm_split_type(MPI_COMM_WORLD, MPI_COMM_TYPE_SHARED, 0, MPI_INFO_NULL, &node);
  int ranks_on_node = 1;
  MPI_Comm_size(node, &ranks_on_node);
  MPI_Comm_free(&node);
  const int threads = max_threads();
  const char* advice = "start it with `mpirun --bind-to none` or `--map-by slot:PE=<threads>`";
  if (threads > cores) {
    std::fprintf(
        stderr,
        "rank %d: warning: %d OpenMP threads share the %d core(s) this rank is bound to; %s\n",
        this_rank, threads, cores, advice);
  } else if (static_cast<long>(ranks_on_node) * cores < online) {
    std::fprintf(
        stderr,
        "rank %d: warning: bound to %d of this node's %ld cores with %d rank(s) on the node, so "
        "cores stay idle; %s\n",
        this_rank, cores, online, ranks_on_node, advice);
  }
}

}  // namespace

Session::Session(int& argc, char**& argv) {
  if (!is_launched_by_mpi()) return;
  int provided = 0;
  // Only the main thread talks to MPI; the pool's threads never do.
  MPI_Init_thread(&argc, &argv, MPI_THREAD_FUNNELED, &provided);
  is_initialised = true;
  MPI_Comm_rank(MPI_COMM_WORLD, &this_rank);
  MPI_Comm_size(MPI_COMM_WORLD, &rank_count);
  warn_about_binding();
  if (this_rank != 0 && !std::freopen("/dev/null", "w", stdout)) {
    std::fprintf(stderr, "rank %d: cannot silence stdout\n", this_rank);
  }
}

Session::~Session() {
  detail::run_session_end_hooks();
  if (!is_initialised) return;
  // The end of the job: a rank that failed alone (end_with_error) is waiting for this barrier.
  if (!is_ended) MPI_Barrier(MPI_COMM_WORLD);
  MPI_Finalize();
}

int rank() { return this_rank; }
int size() { return rank_count; }

void end_with_error(int code) {
  if (rank_count == 1) return;
  if (this_rank == 0) MPI_Abort(MPI_COMM_WORLD, code);
  MPI_Request end;
  MPI_Ibarrier(MPI_COMM_WORLD, &end);
  const double deadline = MPI_Wtime() + 30.0;
  int is_done = 0;
  while (MPI_Test(&end, &is_done, MPI_STATUS_IGNORE) == MPI_SUCCESS && !is_done) {
    if (MPI_Wtime() > deadline) MPI_Abort(MPI_COMM_WORLD, code);
    usleep(10000);
  }
  is_ended = true;
}

std::vector<std::string> map(std::size_t count, const ShareTask& share) {
  std::vector<std::size_t> mine;
  for (std::size_t i = static_cast<std::size_t>(this_rank); i < count;
       i += static_cast<std::size_t>(rank_count)) {
    mine.push_back(i);
  }
  if (rank_count == 1) return share(mine);
  std::string block(1, kOk);
  try {
    const std::vector<std::string> results = share(mine);
    if (results.size() != mine.size()) throw std::logic_error("farm: a share lost results");
    for (const std::string& r : results) append_block(block, r);
  } catch (const InputError& e) {
    block = std::string(1, kInput) + e.what();
  } catch (const NumericalError& e) {
    block = std::string(1, kNumerical) + e.what();
  } catch (const std::exception& e) {
    block = std::string(1, kOther) + e.what();
  }
  die_if_told();

  // Rank 0 puts the shares back in item order (or picks the lowest rank's error) for everyone.
  std::string answer;
  if (this_rank == 0) {
    const std::vector<std::string> blocks = gather(block);
    for (const std::string& b : blocks) {
      if (b[0] != kOk) answer = b;
      if (!answer.empty()) break;
    }
    if (answer.empty()) {
      std::vector<std::vector<std::string>> shares;
      for (std::size_t r = 0; r < blocks.size(); ++r) {
        std::size_t at = 1;
        const std::size_t n = (count + blocks.size() - 1 - r) / blocks.size();
        shares.push_back(split_blocks(blocks[r], at, n));
      }
      answer = std::string(1, kOk);
      for (std::size_t i = 0; i < count; ++i) {
        append_block(answer, shares[i % shares.size()][i / shares.size()]);
      }
    }
  } else {
    gather(block);
  }
  answer = broadcast(answer);
  if (answer[0] != kOk) rethrow(answer[0], answer.substr(1));
  std::size_t at = 1;
  return split_blocks(answer, at, count);
}

std::string broadcast(const std::string& bytes) {
  if (rank_count == 1) return bytes;
  std::uint64_t n = bytes.size();
  MPI_Bcast(&n, 1, MPI_UINT64_T, 0, MPI_COMM_WORLD);
  std::string out = this_rank == 0 ? bytes : std::string(n, '\0');
  MPI_Bcast(out.data(), checked_int(n), MPI_CHAR, 0, MPI_COMM_WORLD);
  return out;
}

}  // namespace dem::farm
