#pragma once
// Session ownership when several replicas share one store: a replica
// processes a session's frames only under a lease in the store (owner replica
// id, epoch, expiry). A lease is taken when it is free (released at shutdown,
// or expired: its owner died or stopped using it), kept alive while frames
// come (every commit extends it, a renewal thread covers pauses) and released
// at shutdown. Every epoch is new, so a replica that lost a lease (paused,
// partitioned, revoked by an operator's reset) can never write again under
// it: the store refuses its commits (fencing, see PostgresStorage).
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <functional>
#include <mutex>
#include <string>
#include <thread>
#include <unordered_map>
#include <utility>
#include <vector>

#include <grpcpp/support/status.h>

namespace ulysse::server {

// The store's side of leases (PostgresStorage). Methods throw
// StoreUnavailable when the store cannot be reached.
class LeaseStore {
 public:
  virtual ~LeaseStore() = default;

  struct Grant {
    bool exists = false;   // the session exists
    bool granted = false;  // this replica holds it now, under `epoch`
    int64_t epoch = 0;
    std::string holder;          // not granted: who holds it
    int64_t holder_ms_left = 0;  // and for how long still
  };
  // Takes the session's lease when it is free, expired or already this
  // replica's (a restarted replica takes its own back at once); `force`
  // takes it from a live owner too (an operator's reset). A new epoch each time.
  virtual Grant AcquireLease(const std::string& session_id, bool force) = 0;
  // Extends the leases still held under these epochs; returns the sessions
  // among them that this replica no longer holds.
  virtual std::vector<std::string> RenewLeases(const std::vector<std::pair<std::string, int64_t>>& held) = 0;
  // Frees these leases (empty: every lease of this replica) for another
  // replica to take at once.
  virtual void ReleaseLeases(const std::vector<std::pair<std::string, int64_t>>& held) = 0;
  // False while the store is unreachable; `why` says since when and why.
  virtual bool Reachable(std::string* why) const = 0;
  // One round trip, to notice that an unreachable store is back.
  virtual void Probe() = 0;
  virtual const std::string& replica_id() const = 0;
};

struct LeaseOptions {
  std::chrono::milliseconds lease{2000};  // a robot resumes this long after its replica died, at the latest
  std::chrono::milliseconds renew{500};
};

class SessionLeases {
 public:
  // `on_lost(session_id, epoch)` runs on the renewal thread for a lease found
  // lost (taken over, revoked or deleted), so that its runtime is dropped.
  SessionLeases(LeaseStore* store, LeaseOptions options, std::function<void(const std::string&, int64_t)> on_lost);
  ~SessionLeases();  // Stop()
  SessionLeases(const SessionLeases&) = delete;
  SessionLeases& operator=(const SessionLeases&) = delete;

  // The epoch under which this replica may process the session: the lease
  // it holds, or a new one taken from the store. UNAVAILABLE while another
  // replica holds it or the store is unreachable (the client retries,
  // through the proxy), NOT_FOUND for an unknown session.
  grpc::Status Hold(const std::string& session_id, bool force, int64_t* epoch);
  // Forgets a lease that a commit found lost.
  void Forget(const std::string& session_id, int64_t epoch);
  bool Holds(const std::string& session_id) const;
  const std::string& replica_id() const { return store_->replica_id(); }
  // Stops renewing and frees every lease (shutdown, after the last commit).
  void ReleaseAll();
  void Stop();

 private:
  struct Held {
    int64_t epoch = 0;
    std::chrono::steady_clock::time_point used;
  };
  void RenewLoop();
  void RenewOnce();

  LeaseStore* store_;
  const LeaseOptions options_;
  std::function<void(const std::string&, int64_t)> on_lost_;
  mutable std::mutex mutex_;
  std::condition_variable cv_;
  std::unordered_map<std::string, Held> held_;
  bool stopping_ = false;
  std::thread renewer_;
};

}  // namespace ulysse::server
