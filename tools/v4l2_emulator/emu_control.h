#pragma once
// What a test can change while the emulated camera runs: plugged or not, an extra delay
// per frame, and every Nth frame corrupt. Commands (one per line in the control file, or
// one per call of headcast_v4l2_emu_control()):
//   unplug | plug (alias replug) | slow MS | corrupt N | normal (plugged, slow 0, corrupt 0)
#include <ctime>
#include <string>

namespace headcast::v4l2emu {

struct ControlState {
  bool plugged = true;
  int slow_ms = 0;        // added to every frame interval
  int corrupt_every = 0;  // 0: never; N: frames N-1, 2N-1, ... are damaged
};

// Applies one command to `state`. Returns false for an unknown or malformed command.
bool apply_command(const std::string& command, ControlState& state);

// The file named by HEADCAST_V4L2_EMU_CONTROL. Its whole content is the desired state
// (defaults, then each line applied in order), so a test simply rewrites it.
class ControlFile {
 public:
  void set_path(const std::string& path);
  // Re-reads the file; returns true and fills `state` only when its content changed.
  bool poll_changes(ControlState& state);

 private:
  std::string path_;
  std::string last_content_;
  bool have_content_ = false;
};

}  // namespace headcast::v4l2emu
