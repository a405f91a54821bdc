#pragma once
// A small MPI communicator: the collectives the domain decomposition and the
// halo exchange need, typed for the code's values. Built without MPI
// (KILONOVA_HAVE_MPI undefined) the same interface is a single rank, and
// Communicator::single() is that single rank in either build, so serial code
// paths and unit tests never touch MPI. <mpi.h> stays in communicator.cpp.
#include <cstddef>
#include <cstdint>
#include <span>
#include <type_traits>
#include <vector>

namespace kilonova {

// MPI_Init_thread (MPI_THREAD_FUNNELED: only the thread that called it, the
// one outside OpenMP regions, makes MPI calls) and MPI_Finalize. Leaves an
// MPI that someone else initialised alone. A no-op without MPI.
class MpiSession {
 public:
  MpiSession(int* argc, char*** argv);
  ~MpiSession();
  MpiSession(const MpiSession&) = delete;
  MpiSession& operator=(const MpiSession&) = delete;

 private:
  bool owns_ = false;
};

enum class Reduction { min, max, sum };

// What a communicator's collectives cost this rank: wall time inside MPI
// calls (waiting for slower ranks included) and bytes sent to other ranks.
struct CommunicationStats {
  double seconds = 0.0;
  std::uint64_t bytes = 0;
  std::uint64_t calls = 0;

  // What was spent between `before` and this.
  CommunicationStats operator-(const CommunicationStats& before) const {
    return {seconds - before.seconds, bytes - before.bytes, calls - before.calls};
  }
};

class Communicator {
 public:
  // MPI_COMM_WORLD (after MpiSession); a single rank without MPI.
  Communicator();
  // One rank, no MPI calls, in either build.
  static Communicator single();
  // MPI_COMM_WORLD if MPI is initialised (and not yet finalised), else single().
  static Communicator current();

  // Counted over this object's calls (copies count on their own).
  const CommunicationStats& stats() const { return stats_; }

  // Ends every rank's process (MPI_Abort): for a failure on one rank while
  // the others may wait in a collective. Without MPI, returns.
  void abort(int exit_code) const;

  int rank() const { return rank_; }
  int size() const { return size_; }
  void barrier() const;

  // The lowest rank of those sharing this rank's node (its memory: an
  // MPI_COMM_TYPE_SHARED split), which names the node; 0 for a single rank.
  // Collective.
  int node_leader() const;

#ifdef KILONOVA_HAVE_MPI
  // The MPI communicator (MPI_COMM_WORLD; MPI_COMM_SELF for single()) for
  // libraries that take one, such as parallel HDF5, as its Fortran handle so
  // that this header needs no <mpi.h>: MPI_Comm_f2c(fortran_handle()).
  int fortran_handle() const;
#endif

  double allreduce(double value, Reduction op) const;
  long allreduce(long value, Reduction op) const;
  std::uint64_t allreduce(std::uint64_t value, Reduction op) const;
  // Element-wise, in place (histograms: one message for many values).
  void allreduce(std::span<double> values, Reduction op) const;
  void allreduce(std::span<std::uint64_t> values, Reduction op) const;

  template <class T>
  T allreduce_min(T value) const {
    return allreduce(value, Reduction::min);
  }
  template <class T>
  T allreduce_max(T value) const {
    return allreduce(value, Reduction::max);
  }
  template <class T>
  T allreduce_sum(T value) const {
    return allreduce(value, Reduction::sum);
  }

  // Every rank's value, indexed by rank.
  template <class T>
  std::vector<T> allgather(const T& value) const {
    static_assert(std::is_trivially_copyable_v<T>);
    std::vector<T> out(static_cast<std::size_t>(size_));
    allgather_bytes(&value, sizeof(T), out.data());
    return out;
  }

  // buckets[r] goes to rank r (buckets.size() == size()). Returns what this
  // rank received, concatenated in source-rank order; received_counts, if
  // given, gets how many came from each rank. Records travel as bytes.
  template <class T>
  std::vector<T> alltoallv(const std::vector<std::vector<T>>& buckets,
                           std::vector<std::size_t>* received_counts = nullptr) const {
    static_assert(std::is_trivially_copyable_v<T>);
    std::vector<std::size_t> send_counts(buckets.size());
    std::size_t total = 0;
    for (std::size_t r = 0; r < buckets.size(); ++r) total += send_counts[r] = buckets[r].size();
    std::vector<T> send;
    send.reserve(total);
    for (const auto& bucket : buckets) send.insert(send.end(), bucket.begin(), bucket.end());
    const std::vector<std::size_t> recv_counts = exchange_counts(send_counts);
    std::size_t received = 0;
    for (std::size_t c : recv_counts) received += c;
    std::vector<T> out(received);
    alltoallv_bytes(send.data(), send_counts, out.data(), recv_counts, sizeof(T));
    if (received_counts) *received_counts = recv_counts;
    return out;
  }

  template <class T>
  void broadcast(T& value, int root = 0) const {
    static_assert(std::is_trivially_copyable_v<T>);
    broadcast_bytes(&value, 1, sizeof(T), root);
  }
  template <class T>
  void broadcast(std::vector<T>& values, int root = 0) const {
    static_assert(std::is_trivially_copyable_v<T>);
    std::uint64_t n = values.size();
    broadcast(n, root);
    values.resize(n);
    broadcast_bytes(values.data(), n, sizeof(T), root);
  }

 private:
  explicit Communicator(bool world);
  friend class CommunicationTimer;

  // Byte-level cores (communicator.cpp). Counts are in records of
  // record_size bytes; MPI carries them as a contiguous type of that size,
  // so the int limit of MPI counts applies to records, not bytes, and a
  // std::overflow_error says when more than INT_MAX records would go to or
  // come from one rank in one call (no chunking).
  void allgather_bytes(const void* value, std::size_t bytes, void* out) const;
  std::vector<std::size_t> exchange_counts(const std::vector<std::size_t>& send_counts) const;
  void alltoallv_bytes(const void* send, const std::vector<std::size_t>& send_counts, void* recv,
                       const std::vector<std::size_t>& recv_counts, std::size_t record_size) const;
  void broadcast_bytes(void* data, std::size_t count, std::size_t record_size, int root) const;

  bool world_ = false;  // false: a single rank, no MPI calls
  mutable CommunicationStats stats_;
  int rank_ = 0, size_ = 1;
};

}  // namespace kilonova
