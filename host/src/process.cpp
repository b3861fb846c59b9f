#include "process.h"

#include <fcntl.h>
#include <pthread.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <csignal>
#include <cstdio>

namespace carmen::host::detail {

namespace {

/// fork + exec with the given descriptors as stdin/stdout/stderr (-1: inherited).
pid_t spawn(const std::vector<std::string>& argv, int in_fd, int out_fd, int err_fd) {
  std::vector<char*> args;
  for (const std::string& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  const pid_t pid = fork();
  if (pid != 0) return pid;
  // carmen blocks its termination signals in every thread but one (main.cpp); the child must
  // not inherit that, or Ctrl-C would not stop it.
  sigset_t none;
  sigemptyset(&none);
  pthread_sigmask(SIG_SETMASK, &none, nullptr);
  if (in_fd >= 0) dup2(in_fd, STDIN_FILENO);
  if (out_fd >= 0) dup2(out_fd, STDOUT_FILENO);
  if (err_fd >= 0) dup2(err_fd, STDERR_FILENO);
  execvp(args[0], args.data());
  _exit(127);
}

int wait_for(pid_t pid) {
  int status = 0;
  while (waitpid(pid, &status, 0) < 0)
    if (errno != EINTR) return 127;
  if (WIFEXITED(status)) return WEXITSTATUS(status);
  if (WIFSIGNALED(status)) return 128 + WTERMSIG(status);
  return 127;
}

}  // namespace

int run_process(const std::vector<std::string>& argv, const std::string& log,
                const std::string* input) {
  if (argv.empty()) return 127;
  int log_fd = -1;
  if (!log.empty()) {
    log_fd = open(log.c_str(), O_WRONLY | O_CREAT | O_APPEND | O_CLOEXEC, 0644);
    if (log_fd < 0) return 127;
  }
  int pipe_fd[2] = {-1, -1};
  int in_fd = -1;
  if (input != nullptr) {
    if (pipe2(pipe_fd, O_CLOEXEC) != 0) return 127;
    in_fd = pipe_fd[0];
  } else {
    in_fd = open("/dev/null", O_RDONLY | O_CLOEXEC);
  }
  const pid_t pid = spawn(argv, in_fd, log_fd, log_fd);
  if (in_fd >= 0) close(in_fd);
  if (log_fd >= 0) close(log_fd);
  if (input != nullptr) {
    // The child may exit before reading everything: a broken pipe is its business.
    void (*old)(int) = std::signal(SIGPIPE, SIG_IGN);
    std::size_t done = 0;
    while (pid > 0 && done < input->size()) {
      const ssize_t n = write(pipe_fd[1], input->data() + done, input->size() - done);
      if (n <= 0 && errno != EINTR) break;
      if (n > 0) done += static_cast<std::size_t>(n);
    }
    close(pipe_fd[1]);
    std::signal(SIGPIPE, old);
  }
  return pid < 0 ? 127 : wait_for(pid);
}

std::string first_output_line(const std::vector<std::string>& argv) {
  if (argv.empty()) return "";
  int fd[2];
  if (pipe2(fd, O_CLOEXEC) != 0) return "";
  const int null_fd = open("/dev/null", O_RDWR | O_CLOEXEC);
  const pid_t pid = spawn(argv, null_fd, fd[1], null_fd);
  close(fd[1]);
  if (null_fd >= 0) close(null_fd);
  std::string out;
  char buf[256];
  ssize_t n;
  while ((n = read(fd[0], buf, sizeof buf)) > 0) out.append(buf, static_cast<std::size_t>(n));
  close(fd[0]);
  if (pid < 0 || wait_for(pid) != 0) return "";
  return out.substr(0, out.find('\n'));
}

}  // namespace carmen::host::detail
