#include "codegen/sitl_link.h"

#include <arpa/inet.h>
#include <fcntl.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <poll.h>
#include <signal.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstring>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <vector>

#include "codegen/build.h"
#include "codegen/design_data.h"
#include "codegen/generate.h"
#include "codegen/package.h"
#include "codegen/reference.h"
#include "codegen/target.h"

namespace amcgen::codegen {

namespace fs = std::filesystem;

namespace {

constexpr int kTimeoutMs = 30000;

void read_all(int fd, void* p, std::size_t n) {
  auto* b = static_cast<unsigned char*>(p);
  while (n > 0) {
    pollfd pf = {fd, POLLIN, 0};
    if (poll(&pf, 1, kTimeoutMs) <= 0) throw std::runtime_error("sitl: the application did not answer within 30 s");
    const ssize_t r = ::read(fd, b, n);
    if (r <= 0) throw std::runtime_error("sitl: the application closed the connection");
    b += r;
    n -= static_cast<std::size_t>(r);
  }
}

void write_all(int fd, const void* p, std::size_t n) {
  const auto* b = static_cast<const unsigned char*>(p);
  while (n > 0) {
    const ssize_t w = ::send(fd, b, n, MSG_NOSIGNAL);
    if (w <= 0) throw std::runtime_error("sitl: the application closed the connection");
    b += w;
    n -= static_cast<std::size_t>(w);
  }
}

}  // namespace

struct SitlLink::Impl {
  int listen_fd = -1, fd = -1;
  pid_t pid = -1;
  std::string summary_path;
  Program program;
  std::unique_ptr<ProgramIo> io;
  bool adaptive = false, impedance = false;
  std::uint32_t n_outputs = 0, n_mix = 0;
  std::vector<unsigned char> reply;

  ~Impl() {
    if (fd >= 0) ::close(fd);
    if (listen_fd >= 0) ::close(listen_fd);
    if (pid > 0) {
      ::kill(pid, SIGTERM);
      ::waitpid(pid, nullptr, 0);
    }
  }
};

SitlLink::SitlLink(const std::string& pkg, bool adaptive, bool impedance, const std::string& log_path,
                   const std::string& mission_path)
    : impl_(std::make_unique<Impl>()) {
  Impl& m = *impl_;
  const PackageBuild b = existing_build(pkg, BuildFor::target);
  const fs::path app = fs::absolute(fs::path(b.dir) / "amc_flight");
  if (!fs::is_regular_file(app))
    throw std::runtime_error(pkg + ": no flight application in the target build; run `amcgen build " + pkg +
                             " --for target`");
  const DesignData d = read_design((fs::path(pkg) / "design.json").string());
  const nlohmann::json man = nlohmann::json::parse(read_file_bytes((fs::path(pkg) / "manifest.json").string()));
  m.program = generate_sources(d, load_target(man.at("target").get<std::string>()),
                               numeric_from_name(man.at("numeric").get<std::string>()))
                  .program;
  m.io = std::make_unique<ProgramIo>(m.program);
  m.adaptive = adaptive;
  m.impedance = impedance;

  m.listen_fd = ::socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  a.sin_port = 0;
  socklen_t len = sizeof a;
  if (m.listen_fd < 0 || ::bind(m.listen_fd, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0 ||
      ::listen(m.listen_fd, 1) != 0 || ::getsockname(m.listen_fd, reinterpret_cast<sockaddr*>(&a), &len) != 0)
    throw std::runtime_error(std::string("sitl: cannot listen on 127.0.0.1: ") + std::strerror(errno));
  const std::string port = std::to_string(ntohs(a.sin_port));

  std::vector<std::string> args = b.emulator;
  args.push_back(app.string());
  for (const char* s : {"--sitl"}) args.push_back(s);
  args.push_back(port);
  if (!log_path.empty()) {
    args.push_back("--log");
    args.push_back(fs::absolute(log_path).string());
  }
  if (!mission_path.empty()) {
    args.push_back("--mission");
    args.push_back(fs::absolute(mission_path).string());
  }
  m.summary_path = (fs::path(b.dir) / ("sitl_summary_" + port + ".json")).string();
  const int out = ::open(m.summary_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (out < 0) throw std::runtime_error("sitl: cannot write " + m.summary_path);
  std::vector<char*> argv;
  for (auto& s : args) argv.push_back(s.data());
  argv.push_back(nullptr);
  m.pid = ::fork();
  if (m.pid == 0) {
    ::dup2(out, STDOUT_FILENO);
    ::execvp(argv[0], argv.data());
    _exit(127);
  }
  ::close(out);
  if (m.pid < 0) throw std::runtime_error("sitl: cannot start " + args[0]);

  // Wait for the connection, or for the application to give up first (a bad mission file: its reason on stderr).
  pollfd pf = {m.listen_fd, POLLIN, 0};
  int waited = 0, st = 0;
  for (; waited < kTimeoutMs && poll(&pf, 1, 100) <= 0; waited += 100)
    if (::waitpid(m.pid, &st, WNOHANG) == m.pid) {
      m.pid = -1;
      throw std::runtime_error("sitl: " + app.string() + " exited before connecting (status " +
                               std::to_string(WIFEXITED(st) ? WEXITSTATUS(st) : -1) + ")");
    }
  if (waited >= kTimeoutMs)
    throw std::runtime_error("sitl: " + app.string() + " did not connect within 30 s (is " + args[0] + " installed?)");
  m.fd = ::accept4(m.listen_fd, nullptr, nullptr, SOCK_CLOEXEC);
  const int one = 1;
  ::setsockopt(m.fd, IPPROTO_TCP, TCP_NODELAY, &one, sizeof one);
  char hello[20];
  read_all(m.fd, hello, sizeof hello);
  std::uint32_t counts[3];
  std::memcpy(counts, hello + 8, sizeof counts);
  if (std::memcmp(hello, "AMCSITL1", 8) != 0 || counts[0] != m.program.inputs.size() ||
      counts[1] != m.program.outputs.size())
    throw std::runtime_error("sitl: the application is not this package's (its hello does not match)");
  m.n_outputs = counts[1];
  m.n_mix = counts[2];
  m.reply.resize(8 * (4 + 3) + 8 + 8 * m.n_mix);
}

SitlLink::~SitlLink() = default;

ControlOutput SitlLink::step(const Sensors& s, const PeriodReference& r) {
  Impl& m = *impl_;
  const std::vector<double> in = m.io->from_reference(s, r, m.adaptive, m.impedance);
  std::vector<unsigned char> msg(1 + 8 + 8 * in.size());
  msg[0] = 'S';
  std::memcpy(msg.data() + 1, &s.t, 8);
  std::memcpy(msg.data() + 9, in.data(), 8 * in.size());
  write_all(m.fd, msg.data(), msg.size());
  read_all(m.fd, m.reply.data(), m.reply.size());
  ControlOutput o;
  double y[7];
  std::memcpy(y, m.reply.data(), sizeof y);
  for (int k = 0; k < 4; ++k) o.u_b(k) = y[k];
  for (std::size_t k = 0; k < 3; ++k) o.tau[k] = y[4 + k];
  std::uint32_t safety = 0;
  std::memcpy(&o.status, m.reply.data() + 56, 4);
  std::memcpy(&safety, m.reply.data() + 60, 4);
  if (safety != 0) ++safe_periods_;
  return o;
}

nlohmann::json SitlLink::finish() {
  Impl& m = *impl_;
  const unsigned char quit = 'Q';
  write_all(m.fd, &quit, 1);
  int status = 0;
  ::waitpid(m.pid, &status, 0);
  m.pid = -1;
  std::ifstream f(m.summary_path);
  std::string line, last;
  while (std::getline(f, line))
    if (!line.empty()) last = line;
  f.close();
  fs::remove(m.summary_path);
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0)
    throw std::runtime_error("sitl: the application failed (status " + std::to_string(status) + ")");
  return nlohmann::json::parse(last);
}

}  // namespace amcgen::codegen
