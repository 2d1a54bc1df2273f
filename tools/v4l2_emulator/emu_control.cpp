#include "emu_control.h"

#include <fcntl.h>

#include <cstdio>
#include <cstdlib>
#include <sstream>

#include "real_libc.h"

namespace headcast::v4l2emu {

bool apply_command(const std::string& command, ControlState& state) {
  std::istringstream in(command);
  std::string verb;
  if (!(in >> verb)) return true;  // blank line
  if (verb[0] == '#') return true;
  if (verb == "unplug") {
    state.plugged = false;
  } else if (verb == "plug" || verb == "replug") {
    state.plugged = true;
  } else if (verb == "normal" || verb == "reset") {
    state = ControlState{};
  } else if (verb == "slow" || verb == "corrupt") {
    int n = -1;
    if (!(in >> n) || n < 0) return false;
    (verb == "slow" ? state.slow_ms : state.corrupt_every) = n;
  } else {
    return false;
  }
  return true;
}

void ControlFile::set_path(const std::string& path) {
  if (path == path_) return;
  path_ = path;
  have_content_ = false;
}

bool ControlFile::poll_changes(ControlState& state) {
  if (path_.empty()) return false;
  std::string content;
  const int fd = real().open(path_.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd >= 0) {
    char buf[512];
    ssize_t n;
    while ((n = real().read(fd, buf, sizeof buf)) > 0) content.append(buf, static_cast<size_t>(n));
    real().close(fd);
  }
  // A missing file means "defaults", like an empty one.
  if (have_content_ && content == last_content_) return false;
  have_content_ = true;
  last_content_ = content;
  ControlState next;
  std::istringstream lines(content);
  std::string line;
  while (std::getline(lines, line))
    if (!apply_command(line, next))
      std::fprintf(stderr, "headcast v4l2 emulator: ignoring control line '%s'\n", line.c_str());
  state = next;
  return true;
}

}  // namespace headcast::v4l2emu
