#pragma once
// Durable state of the service behind an interface, so that the embedded
// SQLite store can be replaced by a shared one backing several replicas.
// Records hold opaque serialized blobs (server/convert.h makes them); the
// store only knows keys, sequence numbers and bytes.
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "core/base/error.h"

namespace ulysse::server {

// The store cannot be reached (connection lost, server restarting): nothing
// was written; the caller answers UNAVAILABLE and may retry later.
class StoreUnavailable : public Error {
 public:
  using Error::Error;
};

// Why a frame commit failed, so that the service answers with the right code.
enum class StoreFailure {
  kNone,
  kUnavailable,  // the store is unreachable: UNAVAILABLE, retry
  kFenced,       // the session moved to another replica (shared store): ABORTED
  kGone,         // the session was deleted meanwhile: NOT_FOUND
  kFailed,       // anything else: INTERNAL
};

// A commit's outcome: empty when durable. Converts to its message, so a
// callback taking the message alone still works.
struct StoreError {
  StoreError() = default;
  StoreError(std::string text, StoreFailure why = StoreFailure::kFailed)  // NOLINT: implicit on purpose
      : message(std::move(text)), kind(message.empty() ? StoreFailure::kNone : why) {}
  StoreError(const char* text, StoreFailure why = StoreFailure::kFailed) : StoreError(std::string(text), why) {}  // NOLINT
  bool empty() const { return kind == StoreFailure::kNone; }
  operator const std::string&() const { return message; }  // NOLINT
  std::string message;
  StoreFailure kind = StoreFailure::kNone;
};

struct ModelRecord {
  std::string model_id;      // content hash
  std::string name;
  std::string format;        // "cao" or "obj"
  std::string files_blob;    // the uploaded files (serialized UploadModelRequest)
  std::string summary_blob;  // serialized ulysse.v1.Model
  int64_t size_bytes = 0;
};

struct SessionRow {
  std::string session_id;
  std::string model_id;
  int64_t last_sequence = -1;
  std::string record_blob;   // serialized ulysse.internal.SessionRecord
};

// The result of one acknowledged frame and the session state after it,
// written together atomically.
struct FrameCommit {
  std::string session_id;
  int64_t sequence = 0;
  std::string result_blob;   // serialized ulysse.v1.Localization
  std::string record_blob;   // the session's SessionRecord after the frame
  // Fencing, checked by a shared store: the writer's ownership epoch of the
  // session and the sequence its state followed; the commit is refused
  // (kFenced) unless the store still has both.
  int64_t epoch = 0;
  int64_t previous_sequence = -1;
};

struct StorageStats {
  int64_t commits = 0;       // FrameCommits made durable
  int64_t transactions = 0;  // transactions that carried them (group commit)
};

class Storage {
 public:
  virtual ~Storage() = default;

  // Inserts a model; false when the id already exists (nothing changed).
  virtual bool PutModel(const ModelRecord& model) = 0;
  virtual std::optional<ModelRecord> GetModel(const std::string& model_id) = 0;

  // Inserts a session; false when the id already exists.
  virtual bool CreateSession(const SessionRow& session) = 0;
  virtual std::optional<SessionRow> GetSession(const std::string& session_id) = 0;
  // Sessions with id > after_id in id order, at most `limit`.
  virtual std::vector<SessionRow> ListSessions(const std::string& after_id, int limit) = 0;
  virtual int64_t CountSessions() = 0;
  // Removes a session and its history; false when absent.
  virtual bool DeleteSession(const std::string& session_id) = 0;
  // Replaces the record (operator reset); the history is kept.
  virtual bool UpdateSession(const SessionRow& session) = 0;

  // Makes a frame's result and state durable and then calls `done` (on the
  // store's thread) with an empty string, or the error. Commits are applied
  // in call order; those queued meanwhile share one transaction (group
  // commit). A commit without session_id is a barrier: `done` runs once every
  // earlier commit is durable. The history keeps the latest results.
  using CommitDone = std::function<void(const StoreError& error)>;
  virtual void CommitFrameAsync(FrameCommit commit, CommitDone done) = 0;
  // Blocking form; throws ulysse::Error on failure.
  void CommitFrame(FrameCommit commit);
  virtual std::optional<std::string> GetResult(const std::string& session_id, int64_t sequence) = 0;
  // The session's stored results, newest first, at most `limit`.
  virtual std::vector<std::pair<int64_t, std::string>> RecentResults(const std::string& session_id,
                                                                     int limit) = 0;
  virtual StorageStats Stats() = 0;
  // True for a store that several replicas share: a session may be served by
  // another process, so operator reads come from the store, not memory.
  virtual bool Shared() const { return false; }
};

}  // namespace ulysse::server
