#include "server/metrics.h"

#include <prometheus/text_serializer.h>

#include <sstream>
#include <vector>

namespace ulysse::server {
namespace {
const prometheus::Histogram::BucketBoundaries& Buckets() {
  // Seconds: 0.1 ms to 2 s, about x2.5 per bucket.
  static const prometheus::Histogram::BucketBoundaries b{0.0001, 0.00025, 0.0005, 0.001, 0.0025,
                                                         0.005,  0.01,    0.025,  0.05,  0.1,
                                                         0.25,   0.5,     1.0,    2.0};
  return b;
}
}  // namespace

Metrics::Metrics() : registry_(std::make_shared<prometheus::Registry>()) {
  frames_ = &prometheus::BuildCounter()
                 .Name("ulysse_frames_total")
                 .Help("Frames processed, by tracking status")
                 .Register(*registry_);
  errors_ = &prometheus::BuildCounter()
                 .Name("ulysse_errors_total")
                 .Help("Refused requests, by RPC and gRPC status code")
                 .Register(*registry_);
  replayed_ = &prometheus::BuildCounter()
                   .Name("ulysse_frames_replayed_total")
                   .Help("Resent frames answered from the store")
                   .Register(*registry_)
                   .Add({});
  shed_ = &prometheus::BuildCounter()
               .Name("ulysse_frames_shed_total")
               .Help("Frames refused unprocessed (RESOURCE_EXHAUSTED): they would have waited too long behind other robots' work")
               .Register(*registry_)
               .Add({});
  stage_seconds_ = &prometheus::BuildHistogram()
                        .Name("ulysse_stage_seconds")
                        .Help("Per-frame latency by stage")
                        .Register(*registry_);
  active_sessions_ = &prometheus::BuildGauge()
                          .Name("ulysse_active_sessions")
                          .Help("Sessions loaded in memory")
                          .Register(*registry_)
                          .Add({});
  queue_depth_ = &prometheus::BuildGauge()
                      .Name("ulysse_queue_depth")
                      .Help("Tasks waiting for a worker")
                      .Register(*registry_)
                      .Add({});
  active_streams_ = &prometheus::BuildGauge()
                         .Name("ulysse_active_streams")
                         .Help("Open Localize streams")
                         .Register(*registry_)
                         .Add({});
  for (const char* s : {"ok", "degraded", "lost"}) frames_->Add({{"status", s}});
  for (const char* stage : {"queue", "decode", "track", "persist", "total"}) {
    stage_seconds_->Add({{"stage", stage}}, Buckets());
  }
}

void Metrics::Expose(const std::string& address) {
  exposer_ = std::make_unique<prometheus::Exposer>(address);
  exposer_->RegisterCollectable(registry_);
}

int Metrics::port() const {
  if (!exposer_) return 0;
  const std::vector<int> ports = exposer_->GetListeningPorts();
  return ports.empty() ? 0 : ports.front();
}

void Metrics::FrameProcessed(const std::string& status, double queue_ms, double decode_ms,
                             double track_ms, double persist_ms, double total_ms) {
  frames_->Add({{"status", status}}).Increment();
  stage_seconds_->Add({{"stage", "queue"}}, Buckets()).Observe(queue_ms / 1e3);
  stage_seconds_->Add({{"stage", "decode"}}, Buckets()).Observe(decode_ms / 1e3);
  stage_seconds_->Add({{"stage", "track"}}, Buckets()).Observe(track_ms / 1e3);
  stage_seconds_->Add({{"stage", "persist"}}, Buckets()).Observe(persist_ms / 1e3);
  stage_seconds_->Add({{"stage", "total"}}, Buckets()).Observe(total_ms / 1e3);
}

void Metrics::FrameReplayed() { replayed_->Increment(); }

void Metrics::FrameShed() { shed_->Increment(); }

void Metrics::Error(const std::string& rpc, const std::string& code) {
  errors_->Add({{"rpc", rpc}, {"code", code}}).Increment();
}

void Metrics::SetActiveSessions(double n) { active_sessions_->Set(n); }
void Metrics::SetQueueDepth(double n) { queue_depth_->Set(n); }
void Metrics::SetActiveStreams(double n) { active_streams_->Set(n); }

std::string Metrics::Text() const {
  std::ostringstream out;
  prometheus::TextSerializer().Serialize(out, registry_->Collect());
  return out.str();
}

}  // namespace ulysse::server
