#include "parallel/communicator.hpp"

#include <algorithm>
#include <chrono>
#include <climits>
#include <cstring>
#include <stdexcept>
#include <string>
#include <type_traits>

#ifdef KILONOVA_HAVE_MPI
#include <mpi.h>
#endif

namespace kilonova {

#ifdef KILONOVA_HAVE_MPI
namespace {

void check(int code, const char* what) {
  if (code != MPI_SUCCESS) throw std::runtime_error(std::string("MPI error in ") + what);
}

// MPI counts and displacements are int: refuse rather than wrap.
int as_count(std::size_t n, const char* what) {
  if (n > static_cast<std::size_t>(INT_MAX))
    throw std::overflow_error(std::string(what) + ": more than INT_MAX records in one message");
  return static_cast<int>(n);
}

MPI_Op mpi_op(Reduction op) {
  switch (op) {
    case Reduction::min:
      return MPI_MIN;
    case Reduction::max:
      return MPI_MAX;
    case Reduction::sum:
      return MPI_SUM;
  }
  return MPI_OP_NULL;
}

template <class T>
MPI_Datatype mpi_type();
template <>
MPI_Datatype mpi_type<double>() {
  return MPI_DOUBLE;
}
template <>
MPI_Datatype mpi_type<long>() {
  return MPI_LONG;
}
template <>
MPI_Datatype mpi_type<std::uint64_t>() {
  return MPI_UINT64_T;
}

// A committed contiguous type of one record, freed on scope exit.
struct RecordType {
  MPI_Datatype type = MPI_DATATYPE_NULL;
  explicit RecordType(std::size_t bytes) {
    check(MPI_Type_contiguous(as_count(bytes, "record size"), MPI_BYTE, &type), "Type_contiguous");
    check(MPI_Type_commit(&type), "Type_commit");
  }
  ~RecordType() { MPI_Type_free(&type); }
  RecordType(const RecordType&) = delete;
  RecordType& operator=(const RecordType&) = delete;
};

}  // namespace
#endif

MpiSession::MpiSession([[maybe_unused]] int* argc, [[maybe_unused]] char*** argv) {
#ifdef KILONOVA_HAVE_MPI
  int initialised = 0;
  MPI_Initialized(&initialised);
  if (initialised) return;
  int provided = 0;
  check(MPI_Init_thread(argc, argv, MPI_THREAD_FUNNELED, &provided), "Init_thread");
  owns_ = true;
  if (provided < MPI_THREAD_FUNNELED) {
    MPI_Finalize();
    owns_ = false;
    throw std::runtime_error("MPI does not provide MPI_THREAD_FUNNELED");
  }
#endif
}

MpiSession::~MpiSession() {
#ifdef KILONOVA_HAVE_MPI
  int finalised = 0;
  MPI_Finalized(&finalised);
  if (owns_ && !finalised) MPI_Finalize();
#endif
}

#ifdef KILONOVA_HAVE_MPI
Communicator::Communicator() : Communicator(true) {}
#else
Communicator::Communicator() : Communicator(false) {}
#endif

Communicator Communicator::single() {
  return Communicator(false);
}

Communicator Communicator::current() {
#ifdef KILONOVA_HAVE_MPI
  int initialised = 0, finalised = 0;
  MPI_Initialized(&initialised);
  MPI_Finalized(&finalised);
  if (initialised && !finalised) return Communicator(true);
#endif
  return Communicator(false);
}

// Adds one call's wall time and bytes sent to the communicator's stats.
class CommunicationTimer {
 public:
  CommunicationTimer(const Communicator& comm, std::size_t bytes)
      : stats_(comm.stats_), start_(std::chrono::steady_clock::now()) {
    stats_.bytes += comm.world_ && comm.size_ > 1 ? bytes : 0;
    ++stats_.calls;
  }
  ~CommunicationTimer() {
    stats_.seconds +=
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  }
  CommunicationTimer(const CommunicationTimer&) = delete;
  CommunicationTimer& operator=(const CommunicationTimer&) = delete;

 private:
  CommunicationStats& stats_;
  std::chrono::steady_clock::time_point start_;
};

Communicator::Communicator(bool world) : world_(world) {
#ifdef KILONOVA_HAVE_MPI
  if (!world_) return;
  check(MPI_Comm_rank(MPI_COMM_WORLD, &rank_), "Comm_rank");
  check(MPI_Comm_size(MPI_COMM_WORLD, &size_), "Comm_size");
#endif
}

void Communicator::abort([[maybe_unused]] int exit_code) const {
#ifdef KILONOVA_HAVE_MPI
  if (world_ && size_ > 1) MPI_Abort(MPI_COMM_WORLD, exit_code);
#endif
}

#ifdef KILONOVA_HAVE_MPI
int Communicator::fortran_handle() const {
  static_assert(std::is_same_v<MPI_Fint, int>, "fortran_handle() returns an MPI_Fint as int");
  return MPI_Comm_c2f(world_ ? MPI_COMM_WORLD : MPI_COMM_SELF);
}
#endif

void Communicator::barrier() const {
#ifdef KILONOVA_HAVE_MPI
  if (world_) check(MPI_Barrier(MPI_COMM_WORLD), "Barrier");
#endif
}

int Communicator::node_leader() const {
#ifdef KILONOVA_HAVE_MPI
  if (world_) {
    MPI_Comm node = MPI_COMM_NULL;
    check(MPI_Comm_split_type(MPI_COMM_WORLD, MPI_COMM_TYPE_SHARED, rank_, MPI_INFO_NULL, &node),
          "Comm_split_type");
    int leader = rank_;
    const int status = MPI_Allreduce(MPI_IN_PLACE, &leader, 1, MPI_INT, MPI_MIN, node);
    MPI_Comm_free(&node);
    check(status, "Allreduce");
    return leader;
  }
#endif
  return 0;
}

namespace {

// One rank: every reduction is the identity. Shared by the typed overloads.
template <class T>
T reduce_value(bool world, T value, [[maybe_unused]] Reduction op) {
#ifdef KILONOVA_HAVE_MPI
  if (world)
    check(MPI_Allreduce(MPI_IN_PLACE, &value, 1, mpi_type<T>(), mpi_op(op), MPI_COMM_WORLD),
          "Allreduce");
#else
  (void)world;
#endif
  return value;
}

template <class T>
void reduce_values(bool world, std::span<T> values, [[maybe_unused]] Reduction op) {
#ifdef KILONOVA_HAVE_MPI
  if (world && !values.empty())
    check(MPI_Allreduce(MPI_IN_PLACE, values.data(), as_count(values.size(), "Allreduce"),
                        mpi_type<T>(), mpi_op(op), MPI_COMM_WORLD),
          "Allreduce");
#else
  (void)world, (void)values;
#endif
}

}  // namespace

double Communicator::allreduce(double value, Reduction op) const {
  const CommunicationTimer timer(*this, sizeof value);
  return reduce_value(world_, value, op);
}
long Communicator::allreduce(long value, Reduction op) const {
  const CommunicationTimer timer(*this, sizeof value);
  return reduce_value(world_, value, op);
}
std::uint64_t Communicator::allreduce(std::uint64_t value, Reduction op) const {
  const CommunicationTimer timer(*this, sizeof value);
  return reduce_value(world_, value, op);
}
void Communicator::allreduce(std::span<double> values, Reduction op) const {
  const CommunicationTimer timer(*this, values.size_bytes());
  reduce_values(world_, values, op);
}
void Communicator::allreduce(std::span<std::uint64_t> values, Reduction op) const {
  const CommunicationTimer timer(*this, values.size_bytes());
  reduce_values(world_, values, op);
}

void Communicator::allgather_bytes(const void* value, std::size_t bytes, void* out) const {
  const CommunicationTimer timer(*this, bytes * static_cast<std::size_t>(size_ - 1));
#ifdef KILONOVA_HAVE_MPI
  if (world_) {
    const RecordType type(bytes);
    check(MPI_Allgather(value, 1, type.type, out, 1, type.type, MPI_COMM_WORLD), "Allgather");
    return;
  }
#endif
  std::memcpy(out, value, bytes);
}

std::vector<std::size_t> Communicator::exchange_counts(
    const std::vector<std::size_t>& send_counts) const {
  if (send_counts.size() != static_cast<std::size_t>(size_))
    throw std::invalid_argument("alltoallv: need one bucket per rank");
  const CommunicationTimer timer(*this, sizeof(std::uint64_t) * (send_counts.size() - 1));
#ifdef KILONOVA_HAVE_MPI
  if (world_) {
    std::vector<std::uint64_t> send(send_counts.begin(), send_counts.end()), recv(send.size());
    check(MPI_Alltoall(send.data(), 1, MPI_UINT64_T, recv.data(), 1, MPI_UINT64_T, MPI_COMM_WORLD),
          "Alltoall");
    return {recv.begin(), recv.end()};
  }
#endif
  return send_counts;
}

void Communicator::alltoallv_bytes(const void* send, const std::vector<std::size_t>& send_counts,
                                   void* recv,
                                   [[maybe_unused]] const std::vector<std::size_t>& recv_counts,
                                   std::size_t record_size) const {
  std::size_t to_others = 0;
  for (std::size_t r = 0; r < send_counts.size(); ++r)
    if (static_cast<int>(r) != rank_) to_others += send_counts[r] * record_size;
  const CommunicationTimer timer(*this, to_others);
#ifdef KILONOVA_HAVE_MPI
  if (world_) {
    // Displacements are int too, so the running totals must fit as well.
    const auto layout = [](const std::vector<std::size_t>& counts, std::vector<int>& n,
                           std::vector<int>& offset) {
      std::size_t at = 0;
      for (std::size_t r = 0; r < counts.size(); ++r) {
        n[r] = as_count(counts[r], "alltoallv");
        offset[r] = as_count(at, "alltoallv");
        at += counts[r];
      }
      as_count(at, "alltoallv");
    };
    const std::size_t k = send_counts.size();
    std::vector<int> sn(k), so(k), rn(k), ro(k);
    layout(send_counts, sn, so);
    layout(recv_counts, rn, ro);
    const RecordType type(record_size);
    check(MPI_Alltoallv(send, sn.data(), so.data(), type.type, recv, rn.data(), ro.data(),
                        type.type, MPI_COMM_WORLD),
          "Alltoallv");
    return;
  }
#endif
  if (send_counts[0] > 0) std::memcpy(recv, send, send_counts[0] * record_size);
}

void Communicator::broadcast_bytes([[maybe_unused]] void* data, [[maybe_unused]] std::size_t count,
                                   [[maybe_unused]] std::size_t record_size, int root) const {
  if (root < 0 || root >= size_) throw std::invalid_argument("broadcast: no such root rank");
  const CommunicationTimer timer(
      *this, rank_ == root ? count * record_size * static_cast<std::size_t>(size_ - 1) : 0);
#ifdef KILONOVA_HAVE_MPI
  if (world_ && count > 0) {
    const RecordType type(record_size);
    check(MPI_Bcast(data, as_count(count, "broadcast"), type.type, root, MPI_COMM_WORLD), "Bcast");
  }
#endif
}

}  // namespace kilonova
