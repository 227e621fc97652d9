#include "amcgen/model/process.h"

#include <fcntl.h>
#include <fmt/format.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>

extern char** environ;

namespace amcgen {

namespace {

int spawn_and_wait(const std::vector<std::string>& args, std::string& err, bool capture_stdout) {
  int fd[2];
  if (pipe(fd) != 0) {
    err = fmt::format("pipe: {}", std::strerror(errno));
    return -1;
  }
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  if (capture_stdout)
    posix_spawn_file_actions_adddup2(&actions, fd[1], 1);
  else
    posix_spawn_file_actions_addopen(&actions, 1, "/dev/null", O_WRONLY, 0);
  posix_spawn_file_actions_adddup2(&actions, fd[1], 2);
  posix_spawn_file_actions_addclose(&actions, fd[0]);
  posix_spawn_file_actions_addclose(&actions, fd[1]);
  std::vector<char*> argv;
  for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  pid_t pid = 0;
  const int rc = posix_spawnp(&pid, argv[0], &actions, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  close(fd[1]);
  if (rc != 0) {
    close(fd[0]);
    err = std::strerror(rc);
    return -1;
  }
  char buf[4096];
  for (;;) {
    const ssize_t got = read(fd[0], buf, sizeof buf);
    if (got > 0) {
      err.append(buf, static_cast<std::size_t>(got));
    } else if (got == 0 || errno != EINTR) {
      break;
    }
  }
  close(fd[0]);
  int status = 0;
  while (waitpid(pid, &status, 0) < 0)
    if (errno != EINTR) {
      err = fmt::format("waitpid: {}", std::strerror(errno));
      return -1;
    }
  if (WIFEXITED(status)) return WEXITSTATUS(status);
  err += fmt::format(" (killed by signal {})", WIFSIGNALED(status) ? WTERMSIG(status) : 0);
  return 128;
}

}  // namespace

int run_process(const std::vector<std::string>& args, std::string& err) { return spawn_and_wait(args, err, false); }

int run_process_output(const std::vector<std::string>& args, std::string& output) {
  return spawn_and_wait(args, output, true);
}

// gnuplot echoes the offending script line, marks it with a caret and then prints
// "\"FILE\" line N: MESSAGE": keep that line, or else the last one it printed.
std::string gnuplot_message(const std::string& text) {
  std::string last;
  std::size_t from = 0;
  while (from < text.size()) {
    std::size_t end = text.find('\n', from);
    if (end == std::string::npos) end = text.size();
    const std::string line = text.substr(from, end - from);
    if (!line.empty() && line[0] == '"' && line.find(" line ") != std::string::npos) return line;
    if (line.find_first_not_of(" \t\r") != std::string::npos) last = line;
    from = end + 1;
  }
  return last;
}

std::string gnuplot_quote(const std::string& s) {
  std::string r = "'";
  for (char c : s) {
    if (c == '\'') r += '\'';
    r += c;
  }
  return r + "'";
}

std::string render_gnuplot(const std::string& gnuplot_exe, const std::string& script, const std::string& png,
                           const std::string& datadir) {
  namespace fs = std::filesystem;
  const std::string tmp = png + ".tmp";
  std::string vars = "outfile=" + gnuplot_quote(fs::absolute(tmp).string());
  if (!datadir.empty()) vars += "; datadir=" + gnuplot_quote(fs::absolute(datadir).string());
  std::string err;
  const int status = run_process({gnuplot_exe, "-e", vars, script}, err);
  auto fail = [&](const std::string& why) {
    std::remove(tmp.c_str());
    return fmt::format("plot {}: {}", png, why);
  };
  if (status < 0)
    return fail(fmt::format("cannot run '{}' ({}); install gnuplot (Debian: gnuplot-nox) for plots", gnuplot_exe, err));
  if (status != 0) return fail(fmt::format("{} exited with status {}: {}", gnuplot_exe, status, gnuplot_message(err)));
  std::error_code ec;
  if (fs::file_size(tmp, ec) == 0 || ec) return fail(fmt::format("{} wrote no image", gnuplot_exe));
  if (std::rename(tmp.c_str(), png.c_str()) != 0) return fail(std::strerror(errno));
  return "";
}

}  // namespace amcgen
