#pragma once
// Prometheus metrics of the service (prometheus-cpp). Labels are bounded sets
// (status, code, stage): never a robot or session id.
#include <memory>
#include <string>

#include <prometheus/counter.h>
#include <prometheus/exposer.h>
#include <prometheus/gauge.h>
#include <prometheus/histogram.h>
#include <prometheus/registry.h>

namespace ulysse::server {

class Metrics {
 public:
  Metrics();
  // Serves /metrics on `address` ("127.0.0.1:9464"); throws on a bad address.
  void Expose(const std::string& address);
  // The bound port of the endpoint (useful with "127.0.0.1:0"); 0 when not
  // exposed.
  int port() const;

  // A processed frame: its tracking status ("ok", "degraded", "lost") and
  // stage latencies (milliseconds).
  void FrameProcessed(const std::string& status, double queue_ms, double decode_ms,
                      double track_ms, double persist_ms, double total_ms);
  void FrameReplayed();
  // A frame refused unprocessed: it would have waited too long behind other
  // robots' work (admission control).
  void FrameShed();
  // A refused request, by gRPC status code name.
  void Error(const std::string& rpc, const std::string& code);
  void SetActiveSessions(double n);
  void SetQueueDepth(double n);
  void SetActiveStreams(double n);

  // The text exposition of every metric (tests and the HTTP endpoint).
  std::string Text() const;
  std::shared_ptr<prometheus::Registry> registry() const { return registry_; }

 private:
  std::shared_ptr<prometheus::Registry> registry_;
  std::unique_ptr<prometheus::Exposer> exposer_;
  prometheus::Family<prometheus::Counter>* frames_;
  prometheus::Family<prometheus::Counter>* errors_;
  prometheus::Counter* replayed_;
  prometheus::Counter* shed_;
  prometheus::Family<prometheus::Histogram>* stage_seconds_;
  prometheus::Gauge* active_sessions_;
  prometheus::Gauge* queue_depth_;
  prometheus::Gauge* active_streams_;
};

}  // namespace ulysse::server
