// kilonova_mpi_tests: the src/parallel/ tests on however many ranks mpirun
// starts. Rank 0 prints the usual gtest report; the other ranks print only
// their failures, tagged with the rank. The exit code is non-zero on every
// rank if any rank failed.
#include <gtest/gtest.h>

#include <cstdio>

#include "parallel/communicator.hpp"

namespace {

class RankFailurePrinter : public ::testing::EmptyTestEventListener {
 public:
  explicit RankFailurePrinter(int rank) : rank_(rank) {}
  void OnTestPartResult(const ::testing::TestPartResult& result) override {
    if (result.failed())
      std::fprintf(stderr, "[rank %d] %s:%d: %s\n", rank_,
                   result.file_name() ? result.file_name() : "?", result.line_number(),
                   result.summary());
  }

 private:
  int rank_;
};

}  // namespace

int main(int argc, char** argv) {
  kilonova::MpiSession session(&argc, &argv);
  ::testing::InitGoogleTest(&argc, argv);
  const kilonova::Communicator comm;
  if (comm.rank() != 0) {
    auto& listeners = ::testing::UnitTest::GetInstance()->listeners();
    delete listeners.Release(listeners.default_result_printer());
    listeners.Append(new RankFailurePrinter(comm.rank()));
  }
  const long failed = RUN_ALL_TESTS() != 0 ? 1 : 0;
  return comm.allreduce_max(failed) != 0 ? 1 : 0;
}
