// Runs one long job (load, embed, attack, extract, metrics) on a worker thread while the UI keeps
// drawing. The work never touches what the UI shows: it returns a commit closure that poll() runs on
// the main thread, so a cancelled or failed job leaves the displayed state exactly as it was.
#pragma once

#include <atomic>
#include <functional>
#include <memory>
#include <mutex>
#include <string>
#include <thread>

#include "core/progress.h"

namespace hwm::app {

class JobRunner {
 public:
  using Commit = std::function<void()>;
  using Work = std::function<Commit(Progress&)>;

  struct Status {
    enum class Kind { kNone, kDone, kCancelled, kFailed };
    Kind kind = Kind::kNone;
    std::string job, message;
  };

  JobRunner() = default;
  ~JobRunner();  // requests a stop and joins
  JobRunner(const JobRunner&) = delete;
  JobRunner& operator=(const JobRunner&) = delete;

  // Returns false (and starts nothing) while another job runs.
  bool start(const std::string& name, Work work);
  void cancel();
  bool busy() const { return busy_.load(); }
  double progress() const;
  std::string phase() const;  // the running job's step (Progress::phase), empty when none was named
  std::string name() const;
  // Main thread: when a job has finished, runs its commit (if it succeeded) and reports how it ended.
  Status poll();
  // Blocks until the current job finishes (tests and --script), then polls.
  Status wait();

 private:
  std::jthread thread_;
  std::unique_ptr<Progress> progress_;
  std::atomic<bool> busy_{false}, finished_{false};
  mutable std::mutex mutex_;
  std::string name_;
  Commit commit_;
  Status result_;
};

}  // namespace hwm::app
