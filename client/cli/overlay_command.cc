// `ulysse overlay --session ID --out FILE.png`: the server's drawing of the
// session's last frame with the model and the matches.
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>

#include "client/cli/commands.h"
#include "client/cli/service_util.h"
#include "core/base/error.h"

namespace ulysse::cli {
namespace {

struct OverlayOptions {
  ServiceFlags service;
  std::string session;
  std::string out;
};

int RunOverlay(const OverlayOptions& o) {
  Client client(MakeClientOptions(o.service));
  v1::Overlay overlay;
  const grpc::Status s = client.GetOverlay(o.session, &overlay);
  if (!s.ok()) return ReportError("overlay", s);
  const std::filesystem::path out(o.out);
  if (out.has_parent_path()) std::filesystem::create_directories(out.parent_path());
  std::ofstream file(out, std::ios::binary);
  file.write(overlay.png().data(), static_cast<std::streamsize>(overlay.png().size()));
  if (!file) throw Error(o.out + ": cannot write");
  std::printf("%s: frame %lld of %s\n", o.out.c_str(), static_cast<long long>(overlay.sequence()), o.session.c_str());
  return kExitOk;
}

const bool kRegistered = RegisterCommand([](CLI::App& app) {
  auto* sub = app.add_subcommand("overlay", "PNG of a session's last frame with the model and matches");
  auto o = std::make_shared<OverlayOptions>();
  AddServiceFlags(sub, &o->service);
  sub->add_option("--session", o->session, "session id")->required();
  sub->add_option("--out", o->out, "PNG file to write")->required();
  return Command{sub, [o] { return RunOverlay(*o); }};
});

}  // namespace
}  // namespace ulysse::cli
