#include "server/session_lease.h"

#include <pthread.h>

#include "server/log.h"
#include "server/storage.h"

namespace ulysse::server {

using grpc::Status;
using grpc::StatusCode;

SessionLeases::SessionLeases(LeaseStore* store, LeaseOptions options,
                             std::function<void(const std::string&, int64_t)> on_lost)
    : store_(store), options_(options), on_lost_(std::move(on_lost)) {
  renewer_ = std::thread([this] {
    pthread_setname_np(pthread_self(), "ulysse-lease");
    RenewLoop();
  });
}

SessionLeases::~SessionLeases() { Stop(); }

void SessionLeases::Stop() {
  {
    std::lock_guard lock(mutex_);
    stopping_ = true;
  }
  cv_.notify_all();
  if (renewer_.joinable()) renewer_.join();
}

Status SessionLeases::Hold(const std::string& session_id, bool force, int64_t* epoch) {
  bool held = false;
  if (!force) {
    std::lock_guard lock(mutex_);
    auto it = held_.find(session_id);
    if (it != held_.end()) {
      // Used even when refused below: a robot waiting out a store outage
      // keeps its lease rather than finding it released as idle.
      it->second.used = std::chrono::steady_clock::now();
      *epoch = it->second.epoch;
      held = true;
    }
  }
  std::string why;
  if (!store_->Reachable(&why)) {
    return {StatusCode::UNAVAILABLE, why + "; frames are refused until it is back (nothing acknowledged is lost)"};
  }
  if (held) return Status::OK;
  LeaseStore::Grant grant;
  try {
    grant = store_->AcquireLease(session_id, force);
  } catch (const StoreUnavailable& e) {
    return {StatusCode::UNAVAILABLE, std::string(e.what()) + "; frames are refused until it is back"};
  }
  if (!grant.exists) return {StatusCode::NOT_FOUND, "session_id: no session '" + session_id + "'"};
  if (!grant.granted) {
    return {StatusCode::UNAVAILABLE,
            "session '" + session_id + "' is served by replica '" + grant.holder + "' (its lease runs " +
                std::to_string(grant.holder_ms_left) + " ms more); replica '" + store_->replica_id() +
                "' takes it over once that replica releases it or stops renewing it: retry"};
  }
  {
    std::lock_guard lock(mutex_);
    held_[session_id] = Held{grant.epoch, std::chrono::steady_clock::now()};
  }
  LogInfo("lease_taken", {{"session", session_id}, {"epoch", grant.epoch}, {"forced", force}});
  *epoch = grant.epoch;
  return Status::OK;
}

void SessionLeases::Forget(const std::string& session_id, int64_t epoch) {
  std::lock_guard lock(mutex_);
  auto it = held_.find(session_id);
  if (it != held_.end() && it->second.epoch == epoch) held_.erase(it);
}

bool SessionLeases::Holds(const std::string& session_id) const {
  std::lock_guard lock(mutex_);
  return held_.count(session_id) > 0;
}

void SessionLeases::RenewLoop() {
  std::unique_lock lock(mutex_);
  while (!stopping_) {
    cv_.wait_for(lock, options_.renew, [&] { return stopping_; });
    if (stopping_) return;
    lock.unlock();
    RenewOnce();
    lock.lock();
  }
}

void SessionLeases::RenewOnce() {
  std::string why;
  if (!store_->Reachable(&why)) {
    try {
      store_->Probe();
      LogInfo("store_reachable", {{"replica", store_->replica_id()}});
    } catch (const std::exception&) {
      return;  // still away; the leases are renewed once it is back
    }
  }
  // A lease unused for a whole lease period is released: its robot went
  // elsewhere or paused, and another replica may need it now.
  const auto now = std::chrono::steady_clock::now();
  std::vector<std::pair<std::string, int64_t>> renew, idle;
  {
    std::lock_guard lock(mutex_);
    for (auto it = held_.begin(); it != held_.end();) {
      if (now - it->second.used > options_.lease) {
        idle.emplace_back(it->first, it->second.epoch);
        it = held_.erase(it);
      } else {
        renew.emplace_back(it->first, it->second.epoch);
        ++it;
      }
    }
  }
  try {
    if (!idle.empty()) store_->ReleaseLeases(idle);
    for (const auto& [id, epoch] : idle) on_lost_(id, epoch);
    if (renew.empty()) return;
    const std::vector<std::string> lost = store_->RenewLeases(renew);
    for (const std::string& id : lost) {
      int64_t epoch = -1;
      {
        std::lock_guard lock(mutex_);
        auto it = held_.find(id);
        if (it == held_.end()) continue;
        epoch = it->second.epoch;
        held_.erase(it);
      }
      LogInfo("lease_lost", {{"session", id}, {"epoch", epoch}});
      on_lost_(id, epoch);
    }
  } catch (const std::exception& e) {
    LogWarn("lease_renewal_failed", {{"what", e.what()}});
  }
}

void SessionLeases::ReleaseAll() {
  Stop();
  try {
    store_->ReleaseLeases({});
    std::lock_guard lock(mutex_);
    LogInfo("leases_released", {{"replica", store_->replica_id()}, {"held", static_cast<int64_t>(held_.size())}});
    held_.clear();
  } catch (const std::exception& e) {
    // They expire by themselves: another replica takes them over after one lease period.
    LogWarn("lease_release_failed", {{"what", e.what()}});
  }
}

}  // namespace ulysse::server
