#pragma once
// The real headcastd binary as a child process, as a user starts it: its stdout and stderr
// go to files in the scratch folder; the port is read from its "listening on port N" line.
#include <sys/types.h>

#include <chrono>
#include <string>
#include <vector>

namespace headcast::e2e {

class DaemonProcess {
 public:
  // Starts build/service/headcastd with these arguments (no shell, no quoting needed).
  explicit DaemonProcess(const std::vector<std::string>& args,
                         const std::string& name = "headcastd");
  ~DaemonProcess();  // SIGTERM and wait, if still running

  // Waits until the daemon printed its port (true) or exited / timed out (false).
  bool wait_listening(std::chrono::seconds timeout);
  int port() const { return port_; }
  pid_t pid() const { return pid_; }
  std::string address() const { return "127.0.0.1:" + std::to_string(port_); }
  // Waits for the process to exit: its exit code, or -1 on timeout / a signal.
  int wait_exit(std::chrono::seconds timeout);
  // SIGTERM, then wait_exit.
  int terminate(std::chrono::seconds timeout = std::chrono::seconds(30));
  std::string err() const;  // stderr so far
  std::string out() const;  // stdout so far
  const std::string& err_path() const { return err_path_; }

 private:
  pid_t pid_ = -1;
  int port_ = 0;
  int exit_code_ = -1;
  bool exited_ = false;
  std::string out_path_, err_path_;
};

// Runs `headcast ARGS` (a shell command line after the binary): exit code, stdout, stderr.
struct CommandResult {
  int exit_code = -1;
  std::string out, err;
};
CommandResult run_headcast(const std::string& args);

}  // namespace headcast::e2e
