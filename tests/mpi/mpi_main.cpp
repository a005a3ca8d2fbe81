// Main of the MPI tests. Every rank runs every test; only rank 0 prints gtest's report. A test
// counts as failed when it failed on any rank: each rank's verdict is shared after the test,
// and a rank that passed records a failure naming the ranks that did not, so rank 0's report
// and every rank's exit status agree. Other ranks print their own failure messages to stderr.

#include "core/log.hpp"
#include "parallel/communicator.hpp"

#include <cstdio>
#include <gtest/gtest.h>
#include <sstream>

namespace {

using tubebed::parallel::Communicator;

class FailOnAnyRank : public ::testing::EmptyTestEventListener {
public:
    explicit FailOnAnyRank(Communicator comm) : comm_(comm) {}

    void OnTestPartResult(const ::testing::TestPartResult& result) override {
        if (comm_.isRoot() || !result.failed())
            return;
        std::fprintf(stderr, "[rank %d] %s:%d: %s\n", comm_.rank(),
                     result.file_name() ? result.file_name() : "?", result.line_number(),
                     result.message());
    }

    // gtest calls end-of-test listeners in reverse order of registration, so this runs before
    // the default printer and a failure added here still shows in the report.
    void OnTestEnd(const ::testing::TestInfo& info) override {
        const int failed_here = info.result()->Failed() ? 1 : 0;
        const std::vector<int> failed = comm_.allgather(failed_here);
        std::ostringstream others;
        int count = 0;
        for (int r = 0; r < comm_.size(); ++r)
            if (failed[static_cast<std::size_t>(r)] && r != comm_.rank()) {
                others << (count++ ? ", " : "") << r;
            }
        if (count > 0 && !failed_here)
            ADD_FAILURE() << "failed on rank(s) " << others.str() << " (see their stderr)";
        else if (count > 0 && comm_.isRoot())
            std::fprintf(stderr, "[rank 0] %s.%s also failed on rank(s) %s\n",
                         info.test_suite_name(), info.name(), others.str().c_str());
    }

private:
    Communicator comm_;
};

} // namespace

int main(int argc, char** argv) {
    tubebed::parallel::MpiSession mpi(argc, argv);
    const Communicator world;
    tubebed::log().setRank(world.rank(), world.size());
    ::testing::InitGoogleTest(&argc, argv);
    auto& listeners = ::testing::UnitTest::GetInstance()->listeners();
    if (!world.isRoot())
        delete listeners.Release(listeners.default_result_printer());
    listeners.Append(new FailOnAnyRank(world));
    const int result = RUN_ALL_TESTS();
    return world.max(result);
}
