// What deploy/ holds, checked offline: HAProxy accepts both proxy configs,
// the server configs load (every key known, the store URI valid), and the
// compose and Kubernetes files are YAML with what they must declare.
#include <gtest/gtest.h>

#include <yaml-cpp/yaml.h>

#include <filesystem>
#include <set>

#include "server/config.h"
#include "server/pg_connection.h"
#include "tests/support/ha_cluster.h"

namespace ulysse::testing {
namespace {

const std::filesystem::path kDeploy = std::filesystem::path(ULYSSE_SOURCE_DIR) / "deploy";

TEST(DeployConfig, HaproxyAcceptsBothProxyConfigs) {
  TempDir dir;
  for (const char* cfg : {"haproxy/haproxy.cfg", "k8s/haproxy.cfg"}) {
    const auto log = dir.path() / "check.log";
    EXPECT_EQ(RunCommand({"/usr/sbin/haproxy", "-c", "-f", (kDeploy / cfg).string()}, log), 0)
        << cfg << ": " << ReadText(log);
  }
}

TEST(DeployConfig, ReplicaConfigsLoadWithAValidStore) {
  for (const char* file : {"replica.yaml", "k8s/replica.yaml", "ulysse-server.yaml"}) {
    server::ServerConfig config;
    ASSERT_NO_THROW(server::LoadServerConfigFile((kDeploy / file).string(), &config)) << file;
    if (!config.store.empty()) {
      EXPECT_NO_THROW(server::ParsePgUri(config.store)) << file;
    }
  }
}

TEST(DeployConfig, ComposeRunsPostgresThreeReplicasAndTheProxy) {
  const YAML::Node compose = YAML::LoadFile((kDeploy / "compose.yaml").string());
  for (const char* service : {"postgres", "replica-1", "replica-2", "replica-3", "proxy"}) {
    EXPECT_TRUE(compose["services"][service]) << service;
  }
  // Each replica its own id; all of them on the store, none as root (the image's user).
  std::set<std::string> ids;
  for (const char* service : {"replica-1", "replica-2", "replica-3"}) {
    const YAML::Node command = compose["services"][service]["command"];
    ASSERT_TRUE(command && command.IsSequence()) << service;
    for (size_t i = 0; i + 1 < command.size(); ++i) {
      if (command[i].as<std::string>() == "--replica-id") ids.insert(command[i + 1].as<std::string>());
    }
  }
  EXPECT_EQ(ids.size(), 3u);
}

TEST(DeployConfig, KubernetesManifestsDeclareProbesGraceBudgetsAndScaling) {
  std::map<std::string, YAML::Node> by_kind;
  for (const auto& entry : std::filesystem::directory_iterator(kDeploy / "k8s")) {
    if (entry.path().extension() != ".yaml" || entry.path().filename() == "replica.yaml") continue;
    for (const YAML::Node& doc : YAML::LoadAllFromFile(entry.path().string())) {
      ASSERT_TRUE(doc["kind"]) << entry.path();
      const std::string name = doc["metadata"] ? doc["metadata"]["name"].as<std::string>("") : "";
      by_kind[doc["kind"].as<std::string>() + "/" + name] = doc;
    }
  }
  const YAML::Node deployment = by_kind["Deployment/ulysse-server"];
  ASSERT_TRUE(deployment);
  const YAML::Node pod = deployment["spec"]["template"]["spec"];
  const YAML::Node container = pod["containers"][0];
  EXPECT_TRUE(container["readinessProbe"]["grpc"]);
  EXPECT_TRUE(container["livenessProbe"]["grpc"]);
  // The grace covers the drain (shutdown_grace_s of the replica config).
  server::ServerConfig config;
  server::LoadServerConfigFile((kDeploy / "k8s/replica.yaml").string(), &config);
  EXPECT_GT(pod["terminationGracePeriodSeconds"].as<double>(), config.shutdown_grace_s);
  EXPECT_TRUE(pod["securityContext"]["runAsNonRoot"].as<bool>());
  for (const char* kind : {"Service/ulysse-replicas", "Service/ulysse", "PodDisruptionBudget/ulysse-server",
                           "HorizontalPodAutoscaler/ulysse-server", "Deployment/ulysse-proxy", "Secret/ulysse-secrets",
                           "Kustomization/"}) {
    EXPECT_TRUE(by_kind.count(kind)) << kind;
  }
}

}  // namespace
}  // namespace ulysse::testing
