// The viewer's job runner: work on a worker thread, commit on the main thread, cancel leaves the
// displayed state intact.
#include <gtest/gtest.h>

#include <chrono>
#include <thread>

#include "attacks/attacks.h"
#include "test_meshes.h"
#include "viewer/job_runner.h"

namespace hwm {
namespace {

using Kind = app::JobRunner::Status::Kind;

TEST(JobRunner, CommitsOnThePollingThread) {
  app::JobRunner r;
  int shown = 0;
  std::thread::id commit_thread;
  ASSERT_TRUE(r.start("add", [&](Progress& p) -> app::JobRunner::Commit {
    p.update(0.5);
    return [&] {
      shown = 42;
      commit_thread = std::this_thread::get_id();
    };
  }));
  const auto st = r.wait();
  EXPECT_EQ(st.kind, Kind::kDone);
  EXPECT_EQ(shown, 42);
  EXPECT_EQ(commit_thread, std::this_thread::get_id());
}

TEST(JobRunner, CancellingALongJobStopsItAndLeavesTheDisplayedMeshIntact) {
  const Mesh displayed = read_mesh(test::shared("semiregular/wtt_reg_bunny_6_18_66_258_1026_4098_16386.off"));
  const Mesh before = displayed;
  Mesh shown = displayed;
  app::JobRunner r;
  AttackOptions a;
  a.smooth = 10000000;  // hours of work if not cancelled
  const auto t0 = std::chrono::steady_clock::now();
  ASSERT_TRUE(r.start("smooth", [&, a](Progress& p) -> app::JobRunner::Commit {
    auto result = std::make_shared<AttackResult>(apply_attacks(displayed, a, p));
    return [&shown, result] { shown = result->mesh; };
  }));
  EXPECT_FALSE(r.start("second", [](Progress&) -> app::JobRunner::Commit { return nullptr; })) << "one job at a time";
  std::this_thread::sleep_for(std::chrono::milliseconds(100));
  EXPECT_TRUE(r.busy());
  EXPECT_GT(r.progress(), 0.0);
  r.cancel();
  const auto st = r.wait();
  EXPECT_EQ(st.kind, Kind::kCancelled);
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), 30.0);
  EXPECT_EQ(shown.points, before.points);
  EXPECT_EQ(shown.faces, before.faces);
  EXPECT_FALSE(r.busy());
  // The runner takes the next job.
  EXPECT_TRUE(r.start("next", [](Progress&) -> app::JobRunner::Commit { return [] {}; }));
  EXPECT_EQ(r.wait().kind, Kind::kDone);
}

TEST(JobRunner, AFailureIsReportedAndCommitsNothing) {
  app::JobRunner r;
  bool committed = false;
  r.start("fail", [&](Progress&) -> app::JobRunner::Commit {
    throw Error("bunny.obj: not semiregular");
    return [&] { committed = true; };
  });
  const auto st = r.wait();
  EXPECT_EQ(st.kind, Kind::kFailed);
  EXPECT_EQ(st.message, "bunny.obj: not semiregular");
  EXPECT_FALSE(committed);
}

}  // namespace
}  // namespace hwm
