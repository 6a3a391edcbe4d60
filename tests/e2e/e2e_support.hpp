// Helpers of the end-to-end tests: child processes (killed when the test or the driver ends),
// waiting on conditions with deadlines, and reading the CSV files the tools write.
#pragma once

#include <fcntl.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "common/demos_csv.hpp"

namespace mf::e2e {

/// A child process with stdout and stderr in a log file. The child gets SIGKILL if the driver
/// dies (PR_SET_PDEATHSIG); the destructor kills it too. Not copyable.
class Proc {
 public:
  Proc(const std::vector<std::string>& argv, const std::string& log_path) : argv_(argv), log_(log_path) {
    std::vector<char*> args;
    for (std::string& s : argv_) args.push_back(&s[0]);
    args.push_back(nullptr);
    const pid_t parent = getpid();
    pid_ = fork();
    if (pid_ == 0) {
      prctl(PR_SET_PDEATHSIG, SIGKILL);
      if (getppid() != parent) _exit(127);
      const int fd = open(log_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
      if (fd >= 0) {
        dup2(fd, STDOUT_FILENO);
        dup2(fd, STDERR_FILENO);
        close(fd);
      }
      execv(args[0], args.data());
      _exit(127);
    }
  }
  ~Proc() {
    if (pid_ > 0 && !exited_) {
      ::kill(pid_, SIGKILL);
      int st = 0;
      waitpid(pid_, &st, 0);
    }
  }
  Proc(const Proc&) = delete;
  Proc& operator=(const Proc&) = delete;

  bool started() const { return pid_ > 0; }

  /// True while the child runs (reaps it when it has ended).
  bool running() {
    if (pid_ <= 0 || exited_) return false;
    int st = 0;
    const pid_t r = waitpid(pid_, &st, WNOHANG);
    if (r == pid_) {
      exited_ = true;
      code_ = WIFEXITED(st) ? WEXITSTATUS(st) : 128 + (WIFSIGNALED(st) ? WTERMSIG(st) : 0);
      return false;
    }
    return true;
  }
  /// Waits for the end; its exit code (128 + signal if killed), or -1 after timeout_s.
  int wait(double timeout_s) {
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
    while (running()) {
      if (std::chrono::steady_clock::now() > deadline) return -1;
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    return code_;
  }
  void signal(int sig) {
    if (running()) ::kill(pid_, sig);
  }
  /// Sends sig, waits up to timeout_s; SIGKILL and -1 if it did not end.
  int stop(int sig = SIGINT, double timeout_s = 30) {
    signal(sig);
    const int c = wait(timeout_s);
    if (c == -1) {
      ::kill(pid_, SIGKILL);
      wait(10);
      return -1;
    }
    return c;
  }
  std::string log() const {
    std::ifstream f(log_);
    std::stringstream ss;
    ss << f.rdbuf();
    return ss.str();
  }

 private:
  std::vector<std::string> argv_;
  std::string log_;
  pid_t pid_ = -1;
  bool exited_ = false;
  int code_ = -1;
};

/// Polls pred every 25 ms until it holds (true) or timeout_s passed (false).
inline bool wait_for(const std::function<bool()>& pred, double timeout_s) {
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  for (;;) {
    if (pred()) return true;
    if (std::chrono::steady_clock::now() > deadline) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(25));
  }
}

// ---- CSV --------------------------------------------------------------------------------------
/// Rows of a CSV file as fields (a quoted last field is unquoted; lines starting '#' skipped).
/// The first row is the header. A partially written last line (no newline yet) is left out.
struct Csv {
  std::vector<std::string> header;
  std::vector<std::vector<std::string>> rows;
  int col(const std::string& name) const {
    for (std::size_t i = 0; i < header.size(); ++i)
      if (header[i] == name) return static_cast<int>(i);
    return -1;
  }
};

inline Csv read_csv(const std::string& path) {
  Csv csv;
  std::ifstream f(path);
  if (!f) return csv;
  std::stringstream ss;
  ss << f.rdbuf();
  const std::string text = ss.str();
  std::size_t pos = 0;
  bool first = true;
  while (pos < text.size()) {
    const std::size_t nl = text.find('\n', pos);
    if (nl == std::string::npos) break;  // incomplete line
    const std::string line = text.substr(pos, nl - pos);
    pos = nl + 1;
    if (line.empty() || line[0] == '#') continue;
    if (first) {
      csv.header = mf::apps::split_csv_line(line, path);
      first = false;
    } else {
      csv.rows.push_back(mf::apps::split_csv_line(line, path));
    }
  }
  return csv;
}

inline std::size_t csv_rows(const std::string& path) { return read_csv(path).rows.size(); }

inline void make_clean_dir(const std::string& dir) {
  std::error_code ec;
  std::filesystem::remove_all(dir, ec);
  std::filesystem::create_directories(dir, ec);
}

}  // namespace mf::e2e
