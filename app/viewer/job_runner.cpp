#include "viewer/job_runner.h"

#include "core/error.h"

namespace hwm::app {

JobRunner::~JobRunner() {
  if (thread_.joinable()) {
    thread_.request_stop();
    thread_.join();
  }
}

bool JobRunner::start(const std::string& name, Work work) {
  if (busy_.load()) return false;
  if (thread_.joinable()) thread_.join();
  {
    std::lock_guard lock(mutex_);
    name_ = name;
    commit_ = nullptr;
    result_ = {};
  }
  finished_ = false;
  busy_ = true;
  thread_ = std::jthread([this, name, work = std::move(work)](std::stop_token token) {
    auto progress = std::make_unique<Progress>(token);
    Progress* p = progress.get();
    {
      std::lock_guard lock(mutex_);
      progress_ = std::move(progress);
    }
    Status st;
    st.job = name;
    Commit commit;
    try {
      commit = work(*p);
      p->check();  // a stop requested during the last step still cancels
      st.kind = Status::Kind::kDone;
    } catch (const Cancelled&) {
      st.kind = Status::Kind::kCancelled;
      st.message = name + " cancelled";
      commit = nullptr;
    } catch (const std::exception& e) {
      st.kind = Status::Kind::kFailed;
      st.message = e.what();
      commit = nullptr;
    }
    {
      std::lock_guard lock(mutex_);
      commit_ = std::move(commit);
      result_ = st;
    }
    finished_ = true;
  });
  return true;
}

void JobRunner::cancel() {
  if (busy_.load()) thread_.request_stop();
}

double JobRunner::progress() const {
  std::lock_guard lock(mutex_);
  return progress_ ? progress_->fraction() : 0.0;
}

std::string JobRunner::phase() const {
  std::lock_guard lock(mutex_);
  return progress_ ? progress_->phase_name() : "";
}

std::string JobRunner::name() const {
  std::lock_guard lock(mutex_);
  return name_;
}

JobRunner::Status JobRunner::poll() {
  if (!busy_.load() || !finished_.load()) return {};
  if (thread_.joinable()) thread_.join();
  Commit commit;
  Status st;
  {
    std::lock_guard lock(mutex_);
    commit = std::move(commit_);
    st = result_;
    progress_.reset();
  }
  busy_ = false;
  if (commit) {
    try {
      commit();
    } catch (const std::exception& e) {
      st.kind = Status::Kind::kFailed;
      st.message = e.what();
    }
  }
  return st;
}

JobRunner::Status JobRunner::wait() {
  if (!busy_.load()) return {};
  if (thread_.joinable()) thread_.join();
  return poll();
}

}  // namespace hwm::app
