// The ranks of one job (mpirun -n K dempc ...): a task farm for its independent work items.
// SPDX-License-Identifier: MIT
#pragma once
#include <cstddef>
#include <functional>
#include <string>
#include <vector>

namespace dem::farm {

/// The job's MPI session, alive for the whole of main(). Without DEM_WITH_MPI, or when the
/// program is not started by mpirun, the job is this one process (rank 0 of 1) and nothing
/// changes. On ranks other than 0 stdout goes to /dev/null: rank 0 prints the results.
class Session {
 public:
  Session(int& argc, char**& argv);
  ~Session();
  Session(const Session&) = delete;
  Session& operator=(const Session&) = delete;
};

/// Runs `hook` when the Session ends, before MPI is finalised (the last hook given first): for
/// libraries on top of MPI that must finish first (PetscFinalize).
void at_session_end(std::function<void()> hook);

int rank();  ///< this process's rank, 0 .. size() - 1
int size();  ///< ranks of the job, >= 1

/// True on rank 0, the job's only writer: it alone opens the run cache (SQLite's WAL mode is not
/// safe on network file systems) and writes tables, surrogates and result files.
inline bool is_writer() { return rank() == 0; }

/// Ends this rank's part of the job after an error, before main() returns `code`. Rank 0 ends
/// the whole job at once (MPI_Abort with `code`; what it wrote is complete: results are written
/// atomically). Another rank first waits up to 30 s for every rank to reach the end of the job
/// (an error every rank meets, such as a bad input, then ends it normally, or rank 0's abort
/// does), and ends the job itself otherwise (its error alone: the others may be waiting for it).
/// With one rank it does nothing.
void end_with_error(int code);

/// Computes the results of the given items (indices into the job's list), in that order, on this
/// rank. It may use threads; an exception fails the whole map.
using ShareTask = std::function<std::vector<std::string>(const std::vector<std::size_t>& items)>;

/// The results of `count` items, each computed once on one rank, on every rank in item order.
/// Item i is computed by rank i % size() (a static round-robin share: no messages while the items
/// run, and the same items on the same rank for a given size). Results are opaque bytes: callers
/// serialise them exactly (doubles must round-trip bit for bit) so that every rank continues with
/// the same data as a serial run would. If a share throws, every rank throws the error of the
/// lowest failing rank, as InputError, NumericalError or std::runtime_error after its kind.
std::vector<std::string> map(std::size_t count, const ShareTask& share);

/// Rank 0's `bytes` on every rank (the answer of something only the writer may read).
std::string broadcast(const std::string& bytes);

}  // namespace dem::farm
