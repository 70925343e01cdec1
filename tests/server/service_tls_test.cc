// TLS and mutual TLS over loopback: the real ulysse-server with certificates
// made at test start by the openssl CLI (a throwaway CA, a server certificate
// for 127.0.0.1/localhost, client certificates), the client library and the
// `ulysse` CLI with their TLS options, and every refusal a wrong setup gets.
#include <gtest/gtest.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "tests/server/server_process.h"
#include "tests/support/scratch_dir_test.h"

namespace ulysse::testing {
namespace {

namespace fs = std::filesystem;

constexpr const char* kOpenssl = "/usr/bin/openssl";

struct RunResult {
  int exit_code = -1;  // -1: killed after the timeout
  std::string output;  // stdout and stderr
};

// Runs args[0] (a path) with stdout and stderr into `log`; killed after `timeout`.
RunResult RunBounded(const std::vector<std::string>& args, const fs::path& log,
                     std::chrono::seconds timeout = std::chrono::seconds(20)) {
  const pid_t pid = fork();
  if (pid == 0) {
    const int in = ::open("/dev/null", O_RDONLY);
    const int fd = ::open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    dup2(in, 0);
    dup2(fd, 1);
    dup2(fd, 2);
    std::vector<char*> argv;
    for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    execv(argv[0], argv.data());
    _exit(127);
  }
  RunResult r;
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  int status = 0;
  bool done = false;
  while (std::chrono::steady_clock::now() < deadline) {
    if (waitpid(pid, &status, WNOHANG) == pid) {
      done = true;
      break;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  if (!done) {
    kill(pid, SIGKILL);
    waitpid(pid, &status, 0);
  } else if (WIFEXITED(status)) {
    r.exit_code = WEXITSTATUS(status);
  } else {
    r.exit_code = 128 + WTERMSIG(status);
  }
  std::ifstream f(log);
  std::stringstream s;
  s << f.rdbuf();
  r.output = s.str();
  return r;
}

// Extensions of each kind of certificate; the CN comes from -subj.
constexpr const char* kOpensslConfig = R"([req]
distinguished_name = dn
prompt = no
[dn]
CN = ulysse-test
[ca]
basicConstraints = critical, CA:TRUE
keyUsage = critical, keyCertSign, cRLSign
subjectKeyIdentifier = hash
[server]
basicConstraints = CA:FALSE
keyUsage = critical, digitalSignature, keyEncipherment
extendedKeyUsage = serverAuth
subjectAltName = IP:127.0.0.1, DNS:localhost
[client]
basicConstraints = CA:FALSE
keyUsage = critical, digitalSignature, keyEncipherment
extendedKeyUsage = clientAuth
)";

class TlsTest : public ScratchDirTest {
 protected:
  void SetUp() override {
    ScratchDirTest::SetUp();
    ASSERT_TRUE(fs::exists(kOpenssl)) << kOpenssl << " is missing (scripts/setup installs the openssl package)";
    seq_ = &AirlockRun();
    Write("openssl.cnf", kOpensslConfig);
    ASSERT_TRUE(MakeCa("ca"));
    ASSERT_TRUE(MakeCa("other-ca"));  // trusted by nobody
    ASSERT_TRUE(MakeCert("server", "ca", "server", "localhost"));
    ASSERT_TRUE(MakeCert("client", "ca", "client", "robot-1"));
    ASSERT_TRUE(MakeCert("rogue", "other-ca", "client", "rogue-robot"));
  }
  void TearDown() override {
    if (server_) {
      EXPECT_EQ(server_->Stop(), 0) << server_->Log();
    }
    server_.reset();
    ScratchDirTest::TearDown();
  }

  std::string Path(const std::string& name) const { return (dir_ / name).string(); }

  ::testing::AssertionResult Openssl(std::vector<std::string> args) {
    args.insert(args.begin(), kOpenssl);
    const RunResult r = RunBounded(args, dir_ / "openssl.log");
    if (r.exit_code == 0) return ::testing::AssertionSuccess();
    std::string cmd;
    for (const std::string& a : args) cmd += a + " ";
    return ::testing::AssertionFailure() << cmd << "-> " << r.exit_code << ": " << r.output;
  }
  ::testing::AssertionResult NewKey(const std::string& name) {
    return Openssl({"genpkey", "-algorithm", "EC", "-pkeyopt", "ec_paramgen_curve:P-256", "-out", Path(name + ".key")});
  }
  // A self-signed CA: <name>.pem, <name>.key.
  ::testing::AssertionResult MakeCa(const std::string& name) {
    if (auto r = NewKey(name); !r) return r;
    return Openssl({"req", "-x509", "-new", "-key", Path(name + ".key"), "-subj", "/CN=ulysse test " + name, "-days",
                    "2", "-config", Path("openssl.cnf"), "-extensions", "ca", "-out", Path(name + ".pem")});
  }
  // <name>.pem, <name>.key signed by the CA `ca`, with the extensions `kind`.
  ::testing::AssertionResult MakeCert(const std::string& name, const std::string& ca, const std::string& kind,
                                      const std::string& cn) {
    if (auto r = NewKey(name); !r) return r;
    if (auto r = Openssl({"req", "-new", "-key", Path(name + ".key"), "-subj", "/CN=" + cn, "-config",
                          Path("openssl.cnf"), "-out", Path(name + ".csr")});
        !r) {
      return r;
    }
    return Openssl({"x509", "-req", "-in", Path(name + ".csr"), "-CA", Path(ca + ".pem"), "-CAkey", Path(ca + ".key"),
                    "-set_serial", std::to_string(++serial_), "-days", "2", "-extfile", Path("openssl.cnf"),
                    "-extensions", kind, "-out", Path(name + ".pem")});
  }

  // A TLS server; with `require_client_cert`, mutual TLS with our CA. Each
  // server of a test gets its own folder: the fixture reads the port back
  // from server-1.log there, which must not be an earlier server's.
  ::testing::AssertionResult StartServer(bool require_client_cert) {
    std::vector<std::string> args{"--tls-cert", Path("server.pem"), "--tls-key", Path("server.key")};
    if (require_client_cert) {
      args.push_back("--tls-client-ca");
      args.push_back(Path("ca.pem"));
    }
    const fs::path where = dir_ / ("server-" + std::to_string(++servers_));
    fs::create_directories(where);
    server_ = std::make_unique<ServerProcess>(where / "data", args);
    return server_->Start();
  }

  // A client trusting `ca` ("" : none given), presenting `cert` ("": none).
  ClientOptions TlsOptions(const std::string& ca, const std::string& cert = "") const {
    ClientOptions o = server_->Options();
    o.deadline = std::chrono::seconds(15);
    o.tls = true;
    if (!ca.empty()) o.tls_root_ca_pem = ReadFileBytes(Path(ca + ".pem"));
    if (!cert.empty()) {
      o.tls_client_cert_pem = ReadFileBytes(Path(cert + ".pem"));
      o.tls_client_key_pem = ReadFileBytes(Path(cert + ".key"));
    }
    return o;
  }
  // For calls that must fail: no retries, a short deadline.
  static ClientOptions Refused(ClientOptions o) {
    o.retry_unavailable = false;
    o.deadline = std::chrono::seconds(5);
    return o;
  }

  // Uploads the model, creates `session` and localizes its first frame, which
  // must come back tracked near the ground truth.
  void LocalizeFirstFrame(Client& client, const std::string& session) {
    bool serving = false;
    ASSERT_TRUE(client.Health("", &serving).ok());
    EXPECT_TRUE(serving);
    v1::Model model;
    const grpc::Status up = client.UploadModel(ModelRequestFromFile(seq_->model_path.string()), &model);
    ASSERT_TRUE(up.ok()) << up.error_message();
    EXPECT_EQ(model.edge_count(), static_cast<int>(seq_->model.edges.size()));
    v1::Session s;
    const grpc::Status created = client.CreateSession(SessionFor(*seq_, session, model.model_id()), &s);
    ASSERT_TRUE(created.ok()) << created.error_message();
    v1::Localization r;
    const grpc::Status localized = client.LocalizeFrame(FrameOf(*seq_, session, 0, 0), &r);
    ASSERT_TRUE(localized.ok()) << localized.error_message();
    ASSERT_FALSE(r.has_error()) << r.error().message();
    EXPECT_EQ(r.session_id(), session);
    EXPECT_EQ(r.status(), v1::TRACK_STATUS_OK);
    ASSERT_TRUE(r.has_world_from_cam());
    const StampedPose* gt = TruthAt(*seq_, seq_->frames[0].timestamp);
    ASSERT_NE(gt, nullptr);
    EXPECT_LT(PositionDistance(FromPose(r.world_from_cam()), gt->pose), 0.10);
    EXPECT_LT(RotationDistanceDeg(FromPose(r.world_from_cam()), gt->pose), 2.0);
  }

  // A call that must be refused at the handshake: UNAVAILABLE, quickly.
  void ExpectRefused(const ClientOptions& options, const std::string& what) {
    Client client(Refused(options));
    const auto start = std::chrono::steady_clock::now();
    bool serving = false;
    const grpc::Status s = client.Health("", &serving);
    EXPECT_EQ(s.error_code(), grpc::StatusCode::UNAVAILABLE) << what << ": " << s.error_message();
    EXPECT_LT(std::chrono::steady_clock::now() - start, std::chrono::seconds(5)) << what;
    // Nothing reaches the service either.
    v1::Session session;
    const grpc::Status get = client.GetSession("robot-1", &session);
    EXPECT_EQ(get.error_code(), grpc::StatusCode::UNAVAILABLE) << what << ": " << get.error_message();
  }

  RunResult Cli(std::vector<std::string> args) {
    args.insert(args.begin(), (fs::path(ULYSSE_BINARY_DIR) / "client" / "ulysse").string());
    return RunBounded(args, dir_ / "cli.log", std::chrono::seconds(30));
  }

  const Sequence* seq_ = nullptr;
  std::unique_ptr<ServerProcess> server_;
  int serial_ = 1;
  int servers_ = 0;
};

TEST_F(TlsTest, TlsClientTrustingTheCaLocalizes) {
  ASSERT_TRUE(StartServer(false));
  EXPECT_NE(server_->Log().find("\"tls\":true"), std::string::npos) << server_->Log();
  Client client(TlsOptions("ca"));
  LocalizeFirstFrame(client, "robot-1");
  // The certificate's DNS name is accepted too (the IP name was used above).
  ClientOptions by_name = TlsOptions("ca");
  by_name.tls_server_name = "localhost";
  Client named(by_name);
  v1::Session session;
  const grpc::Status s = named.GetSession("robot-1", &session);
  ASSERT_TRUE(s.ok()) << s.error_message();
  EXPECT_EQ(session.last_sequence(), 0);
}

TEST_F(TlsTest, PlaintextClientIsUnavailable) {
  ASSERT_TRUE(StartServer(false));
  ClientOptions plain = server_->Options();
  ASSERT_FALSE(plain.tls);
  ExpectRefused(plain, "plaintext client");
  // With its retries on, it still ends within the deadline.
  plain.deadline = std::chrono::seconds(5);
  Client retrying(plain);
  const auto start = std::chrono::steady_clock::now();
  v1::Model model;
  EXPECT_EQ(retrying.UploadModel(ModelRequestFromFile(seq_->model_path.string()), &model).error_code(),
            grpc::StatusCode::UNAVAILABLE);
  EXPECT_LT(std::chrono::steady_clock::now() - start, std::chrono::seconds(6));
}

TEST_F(TlsTest, ClientNotTrustingTheCaIsRefused) {
  ASSERT_TRUE(StartServer(false));
  ExpectRefused(TlsOptions("other-ca"), "client trusting another CA");
  ExpectRefused(TlsOptions(""), "client trusting the system roots");
  // The name is checked: a certificate for 127.0.0.1/localhost is not one for another host.
  ClientOptions wrong_name = TlsOptions("ca");
  wrong_name.tls_server_name = "robots.example.com";
  ExpectRefused(wrong_name, "client expecting another server name");
  // The refused clients changed nothing: a good one finds no session.
  Client good(TlsOptions("ca"));
  v1::ListSessionsResponse list;
  ASSERT_TRUE(good.ListSessions(10, "", &list).ok());
  EXPECT_EQ(list.sessions_size(), 0);
}

TEST_F(TlsTest, MutualTlsRequiresAClientCertificateOfTheCa) {
  ASSERT_TRUE(StartServer(true));
  Client robot(TlsOptions("ca", "client"));
  LocalizeFirstFrame(robot, "robot-1");

  // Without a certificate, or with one of another CA: refused, and what they
  // try does not happen.
  for (const char* cert : {"", "rogue"}) {
    SCOPED_TRACE(std::string("client certificate: ") + (*cert ? cert : "none"));
    ExpectRefused(TlsOptions("ca", cert), "mutual TLS");
    Client refused(Refused(TlsOptions("ca", cert)));
    EXPECT_EQ(refused.DeleteSession("robot-1").error_code(), grpc::StatusCode::UNAVAILABLE);
    v1::Session session;
    const grpc::Status s = robot.GetSession("robot-1", &session);
    ASSERT_TRUE(s.ok()) << s.error_message();
    EXPECT_EQ(session.last_sequence(), 0);
  }
  // A plaintext client too.
  ExpectRefused(server_->Options(), "plaintext client");
}

TEST_F(TlsTest, CliHealthWithTlsFlags) {
  ASSERT_TRUE(StartServer(false));
  RunResult r = Cli({"health", "--server", server_->address(), "--tls-ca", Path("ca.pem"), "--timeout-s", "10"});
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_EQ(r.output, "SERVING\n");
  // Plaintext against the TLS server: the failure is reported, not hidden.
  r = Cli({"health", "--server", server_->address(), "--timeout-s", "5"});
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(r.output.find("ulysse health: UNAVAILABLE"), std::string::npos) << r.output;
  r = Cli({"health", "--server", server_->address(), "--tls-ca", Path("other-ca.pem"), "--timeout-s", "5"});
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(r.output.find("UNAVAILABLE"), std::string::npos) << r.output;

  // Mutual TLS: the client certificate flags.
  EXPECT_EQ(server_->Stop(), 0);
  server_.reset();
  ASSERT_TRUE(StartServer(true));
  r = Cli({"health", "--server", server_->address(), "--tls-ca", Path("ca.pem"), "--tls-cert", Path("client.pem"),
           "--tls-key", Path("client.key"), "--timeout-s", "10"});
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_EQ(r.output, "SERVING\n");
  r = Cli({"health", "--server", server_->address(), "--tls-ca", Path("ca.pem"), "--timeout-s", "5"});
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(r.output.find("UNAVAILABLE"), std::string::npos) << r.output;
}

TEST_F(TlsTest, UnreadableKeyStopsTheServerAtStart) {
  server_ = std::make_unique<ServerProcess>(
      dir_ / "data", std::vector<std::string>{"--tls-cert", Path("server.pem"), "--tls-key", Path("missing.key")});
  const ::testing::AssertionResult started = server_->Start();
  EXPECT_FALSE(started);
  EXPECT_NE(server_->Log().find("--tls-key: cannot read"), std::string::npos) << server_->Log();
  EXPECT_FALSE(server_->running());
  server_.reset();
}

}  // namespace
}  // namespace ulysse::testing
