// `ulysse model upload FILE [--name N]`: sends a .cao (with every file it
// includes) or an .obj to the server; prints the model id and counts.
#include <cstdio>
#include <memory>

#include "client/cli/commands.h"
#include "client/cli/service_util.h"

namespace ulysse::cli {
namespace {

struct ModelOptions {
  ServiceFlags service;
  std::string file;
  std::string name;
  bool json = false;
};

int RunUpload(const ModelOptions& o) {
  Client client(MakeClientOptions(o.service));
  v1::Model model;
  const grpc::Status s = client.UploadModel(ModelRequestFromFile(o.file, o.name), &model);
  if (!s.ok()) return ReportError("model upload", s);
  if (o.json) {
    std::printf("%s\n", ToJson(model).c_str());
  } else {
    std::printf("%s%s\n  %d vertices, %d edges, %d faces, %lld bytes\n", model.model_id().c_str(),
                model.already_existed() ? " (already stored)" : "", model.vertex_count(), model.edge_count(),
                model.face_count(), static_cast<long long>(model.size_bytes()));
    for (const auto& w : model.warnings()) std::printf("  warning: %s\n", w.c_str());
  }
  return kExitOk;
}

const bool kRegistered = RegisterCommand([](CLI::App& app) {
  auto* sub = app.add_subcommand("model", "site models on the server");
  sub->require_subcommand(1);
  auto o = std::make_shared<ModelOptions>();
  auto* upload = sub->add_subcommand("upload", "upload a .cao (with its includes) or .obj model");
  AddServiceFlags(upload, &o->service);
  upload->add_option("file", o->file, "model file")->required()->check(CLI::ExistingFile);
  upload->add_option("--name", o->name, "name (default: the file's stem)");
  upload->add_flag("--json", o->json, "print the reply as JSON");
  return Command{sub, [o] { return RunUpload(*o); }};
});

}  // namespace
}  // namespace ulysse::cli
