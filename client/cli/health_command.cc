// `ulysse health`: the server's grpc.health.v1 status. Exit 0 when SERVING.
#include <cstdio>
#include <memory>

#include "client/cli/commands.h"
#include "client/cli/service_util.h"

namespace ulysse::cli {
namespace {

struct HealthOptions {
  ServiceFlags service;
  std::string name;
};

int RunHealth(const HealthOptions& o) {
  Client client(MakeClientOptions(o.service));
  bool serving = false;
  const grpc::Status s = client.Health(o.name, &serving);
  if (!s.ok()) return ReportError("health", s);
  std::printf("%s\n", serving ? "SERVING" : "NOT_SERVING");
  return serving ? kExitOk : kExitFailed;
}

const bool kRegistered = RegisterCommand([](CLI::App& app) {
  auto* sub = app.add_subcommand("health", "is the server serving? (exit 0 when SERVING)");
  auto o = std::make_shared<HealthOptions>();
  AddServiceFlags(sub, &o->service);
  sub->add_option("--service", o->name, "service name (default: the whole server)");
  return Command{sub, [o] { return RunHealth(*o); }};
});

}  // namespace
}  // namespace ulysse::cli
