#include "tests/e2e/daemon_process.h"

#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <fstream>
#include <iterator>
#include <thread>

#include "tests/e2e/e2e_support.h"

namespace headcast::e2e {
namespace {

std::string read_text(const std::string& path) {
  std::ifstream in(path);
  return {std::istreambuf_iterator<char>(in), {}};
}

}  // namespace

DaemonProcess::DaemonProcess(const std::vector<std::string>& args, const std::string& name) {
  static int counter = 0;
  const std::string base = scratch_dir() + "/" + name + "_" + std::to_string(++counter);
  out_path_ = base + ".out";
  err_path_ = base + ".err";
  const std::string bin = std::string(HEADCAST_TEST_BINARY_DIR) + "/service/headcastd";
  std::vector<std::string> argv_text = {bin};
  argv_text.insert(argv_text.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (std::string& a : argv_text) argv.push_back(a.data());
  argv.push_back(nullptr);
  pid_ = fork();
  if (pid_ == 0) {
    const int out = open(out_path_.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    const int err = open(err_path_.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    dup2(out, STDOUT_FILENO);
    dup2(err, STDERR_FILENO);
    execv(bin.c_str(), argv.data());
    _exit(127);
  }
}

DaemonProcess::~DaemonProcess() {
  if (pid_ > 0 && !exited_) terminate();
}

bool DaemonProcess::wait_listening(std::chrono::seconds timeout) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  const std::string key = "listening on port ";
  while (std::chrono::steady_clock::now() < deadline) {
    const std::string text = out();
    if (const size_t at = text.find(key);
        at != std::string::npos && text.find('\n', at) != std::string::npos) {
      port_ = std::stoi(text.substr(at + key.size()));
      return true;
    }
    if (wait_exit(std::chrono::seconds(0)) != -1 || exited_) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  return false;
}

int DaemonProcess::wait_exit(std::chrono::seconds timeout) {
  if (exited_) return exit_code_;
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  for (;;) {
    int status = 0;
    const pid_t r = waitpid(pid_, &status, WNOHANG);
    if (r == pid_) {
      exited_ = true;
      exit_code_ = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
      return exit_code_;
    }
    if (std::chrono::steady_clock::now() >= deadline) return -1;
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
}

int DaemonProcess::terminate(std::chrono::seconds timeout) {
  if (!exited_) kill(pid_, SIGTERM);
  const int code = wait_exit(timeout);
  if (!exited_) {
    kill(pid_, SIGKILL);
    wait_exit(std::chrono::seconds(10));
  }
  return code;
}

std::string DaemonProcess::err() const { return read_text(err_path_); }
std::string DaemonProcess::out() const { return read_text(out_path_); }

CommandResult run_headcast(const std::string& args) {
  static int counter = 0;
  const std::string err_path =
      scratch_dir() + "/headcast_cmd_" + std::to_string(++counter) + ".err";
  CommandResult r;
  r.exit_code = run_command("'" + std::string(HEADCAST_TEST_BINARY_DIR) + "/client/headcast' " +
                                args + " 2>'" + err_path + "'",
                            r.out);
  r.err = read_text(err_path);
  return r;
}

}  // namespace headcast::e2e
