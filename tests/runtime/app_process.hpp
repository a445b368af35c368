// Runs the `fogscreen` app as a child process for the runtime tests: output to a log file,
// signals, waiting with a limit, and a look at the log while it runs.
#pragma once

#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "fog/viewer/image.hpp"

namespace fog::test {

class AppProcess {
 public:
  // Starts FOG_APP with `args`; stdout and stderr go to `log`.
  AppProcess(const std::vector<std::string>& args, std::filesystem::path log) : log_(std::move(log)) {
    pid_ = fork();
    if (pid_ == 0) {
      const int fd = open(log_.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
      if (fd >= 0) {
        dup2(fd, 1);
        dup2(fd, 2);
      }
      std::vector<char*> argv;
      static std::string app = FOG_APP;
      argv.push_back(app.data());
      std::vector<std::string> copy = args;
      for (auto& a : copy) argv.push_back(a.data());
      argv.push_back(nullptr);
      execv(app.c_str(), argv.data());
      _exit(127);
    }
  }
  ~AppProcess() {
    if (pid_ > 0 && !exited_) {
      kill(pid_, SIGKILL);
      int status = 0;
      waitpid(pid_, &status, 0);
    }
  }

  // The exit code, or -1 when it did not exit within `limit` (then it is killed), or
  // 128 + signal when a signal ended it.
  int wait(std::chrono::seconds limit) {
    const auto until = std::chrono::steady_clock::now() + limit;
    while (std::chrono::steady_clock::now() < until) {
      int status = 0;
      const pid_t r = waitpid(pid_, &status, WNOHANG);
      if (r == pid_) {
        exited_ = true;
        if (WIFEXITED(status)) return WEXITSTATUS(status);
        if (WIFSIGNALED(status)) return 128 + WTERMSIG(status);
        return -1;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
    return -1;
  }
  // How often `text` occurs in the log so far.
  size_t count(const std::string& text) const {
    const std::string log = log_text();
    size_t n = 0;
    for (size_t at = log.find(text); at != std::string::npos; at = log.find(text, at + text.size())) ++n;
    return n;
  }
  // Waits until the log contains `text` `times` times (true), or `limit` passes or the process
  // exits (false).
  bool wait_for_log(const std::string& text, std::chrono::seconds limit, size_t times = 1) {
    const auto until = std::chrono::steady_clock::now() + limit;
    while (std::chrono::steady_clock::now() < until) {
      if (count(text) >= times) return true;
      if (exited_) return false;
      int status = 0;
      if (!exited_ && waitpid(pid_, &status, WNOHANG) == pid_) {
        exited_ = true;
        return count(text) >= times;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
    }
    return false;
  }
  void signal(int sig) { kill(pid_, sig); }
  std::string log_text() const {
    std::ifstream in(log_);
    std::stringstream ss;
    ss << in.rdbuf();
    return ss.str();
  }

 private:
  pid_t pid_ = -1;
  bool exited_ = false;
  std::filesystem::path log_;
};

// Fraction of pixels in the rectangle (x0, y0, w, h) brighter than `level` in any channel: the
// sculpture fills the middle of each output densely, the room's points leave it mostly dark.
inline double bright_fraction(const viewer::Image& im, int x0, int y0, int w, int h, int level = 100) {
  size_t n = 0, bright = 0;
  for (int y = y0; y < y0 + h && y < im.height; ++y) {
    for (int x = x0; x < x0 + w && x < im.width; ++x) {
      const uint8_t* p = im.pixel(x, y);
      ++n;
      bright += std::max({p[0], p[1], p[2]}) > level;
    }
  }
  return n ? double(bright) / double(n) : 0.0;
}
// The same over the middle 30 % of an image region (x0, y0, w, h).
inline double centre_bright_fraction(const viewer::Image& im, int x0, int y0, int w, int h) {
  return bright_fraction(im, x0 + w * 35 / 100, y0 + h * 35 / 100, w * 30 / 100, h * 30 / 100);
}

}  // namespace fog::test
