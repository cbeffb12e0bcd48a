// Child processes of the CLI (host/cli/child_process.h).
#include "host/cli/child_process.h"

#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstdio>
#include <thread>

#include "common/base/error.h"

namespace lightcap::cli {
namespace {

std::vector<char*> Argv(const std::string& name, const std::vector<std::string>& args) {
  std::vector<char*> argv;
  argv.push_back(const_cast<char*>(name.c_str()));
  for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  return argv;
}

int ExitCodeOf(int status) { return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status); }

}  // namespace

int RunSelf(const std::vector<std::string>& args, std::string* last_error) {
  static const std::string name = "lightcap";
  std::vector<char*> argv = Argv(name, args);
  std::fflush(stdout);
  std::fflush(stderr);
  int pipe_fds[2] = {-1, -1};
  if (last_error != nullptr && ::pipe(pipe_fds) != 0) throw InputError("cannot start a stage (pipe failed)");
  const pid_t pid = ::fork();
  if (pid < 0) throw InputError("cannot start a stage (fork failed)");
  if (pid == 0) {
    if (last_error != nullptr) {
      ::dup2(pipe_fds[1], 2);
      ::close(pipe_fds[0]);
      ::close(pipe_fds[1]);
    }
    ::execv("/proc/self/exe", argv.data());
    std::fprintf(stderr, "lightcap: cannot run /proc/self/exe\n");
    ::_exit(127);
  }
  if (last_error != nullptr) {
    // The child's stderr, passed through line by line; its last "lightcap: ..." line kept.
    ::close(pipe_fds[1]);
    last_error->clear();
    std::string line;
    char buffer[4096];
    for (;;) {
      const ssize_t n = ::read(pipe_fds[0], buffer, sizeof buffer);
      if (n < 0 && errno == EINTR) continue;
      if (n <= 0) break;
      [[maybe_unused]] const ssize_t w = ::write(2, buffer, static_cast<size_t>(n));
      for (ssize_t i = 0; i < n; ++i) {
        if (buffer[i] != '\n') {
          line += buffer[i];
          continue;
        }
        if (line.rfind("lightcap: ", 0) == 0) *last_error = line.substr(10);
        line.clear();
      }
    }
    if (line.rfind("lightcap: ", 0) == 0) *last_error = line.substr(10);
    ::close(pipe_fds[0]);
  }
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0) {
  }
  return ExitCodeOf(status);
}

pid_t Spawn(const std::filesystem::path& program, const std::vector<std::string>& args,
            const std::filesystem::path& log_file) {
  const std::string name = program.string();
  std::vector<char*> argv = Argv(name, args);
  std::fflush(stdout);
  std::fflush(stderr);
  const pid_t pid = ::fork();
  if (pid < 0) throw InputError("cannot start " + name + " (fork failed)");
  if (pid == 0) {
    const int fd = ::open(log_file.c_str(), O_WRONLY | O_CREAT | O_APPEND, 0644);
    if (fd >= 0) {
      ::dup2(fd, 1);
      ::dup2(fd, 2);
      ::close(fd);
    }
    ::execv(name.c_str(), argv.data());
    std::fprintf(stderr, "cannot run %s\n", name.c_str());
    ::_exit(127);
  }
  return pid;
}

bool WaitFor(pid_t pid, int timeout_ms, int* exit_code) {
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::milliseconds(timeout_ms);
  for (;;) {
    int status = 0;
    const pid_t r = ::waitpid(pid, &status, WNOHANG);
    if (r == pid) {
      *exit_code = ExitCodeOf(status);
      return true;
    }
    if (r < 0) {
      *exit_code = -1;
      return true;
    }
    if (std::chrono::steady_clock::now() >= deadline) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
}

std::filesystem::path SelfDir() { return std::filesystem::read_symlink("/proc/self/exe").parent_path(); }

}  // namespace lightcap::cli
