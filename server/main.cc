// ulysse-server: the localization service. SIGTERM/SIGINT shut it down
// gracefully (exit 0); a bad configuration exits 2 with one line saying why.
#include <pthread.h>

#include <csignal>
#include <cstdio>

#include "core/base/large_buffers.h"
#include "server/config.h"
#include "server/log.h"
#include "server/server.h"

int main(int argc, char** argv) {
  ulysse::KeepLargeBuffersInHeap();
  // Signals are taken by sigwait on the main thread only: block them before
  // any other thread exists so that every thread inherits the mask.
  sigset_t signals;
  sigemptyset(&signals);
  sigaddset(&signals, SIGTERM);
  sigaddset(&signals, SIGINT);
  pthread_sigmask(SIG_BLOCK, &signals, nullptr);

  ulysse::server::ServerConfig config;
  try {
    int exit_code = 0;
    if (!ulysse::server::ParseServerConfig(argc, argv, &config, &exit_code)) return exit_code;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "ulysse-server: %s\n", e.what());
    return 2;
  }
  try {
    ulysse::server::SetupJsonLogging(config.log_level);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "ulysse-server: %s\n", e.what());
    return 2;
  }
  ulysse::server::Server server(config);
  try {
    server.Start();
  } catch (const std::exception& e) {
    ulysse::server::LogError("start_failed", {{"what", e.what()}});
    std::fprintf(stderr, "ulysse-server: %s\n", e.what());
    return 2;
  }
  int signal = 0;
  sigwait(&signals, &signal);
  ulysse::server::LogInfo("signal", {{"signal", signal == SIGTERM ? "SIGTERM" : "SIGINT"}});
  server.Shutdown();
  return 0;
}
