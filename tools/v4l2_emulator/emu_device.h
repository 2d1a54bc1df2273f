#pragma once
// The one emulated V4L2 capture device: its open file handles, negotiated format, mmap
// buffers and the timer thread that fills them. Behaves like a UVC webcam as far as a
// V4L2 program can tell:
//  - every handle is a real eventfd, readable while a filled buffer waits, so poll(),
//    select() and epoll work on it and fd numbers stay unique;
//  - buffers are memfd memory, mapped into the program by mmap();
//  - with no buffer queued when a frame is due, the frame is dropped (sequence skips);
//  - unplugging kills every open handle for good (ENODEV, POLLERR) and makes open() fail
//    with ENOENT until the device is plugged back in; a new open then works again.
#include <linux/videodev2.h>
#include <poll.h>
#include <sys/types.h>

#include <condition_variable>
#include <cstdint>
#include <deque>
#include <map>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "emu_control.h"
#include "emu_frames.h"

namespace headcast::v4l2emu {

// Static configuration from the environment, read when the device is first opened (and
// again whenever it has no open handle, so a test can change it between opens):
//   HEADCAST_V4L2_EMU_SOURCE   pattern (default) | video file | image directory
//   HEADCAST_V4L2_EMU_FPS      default frame rate (30)
//   HEADCAST_V4L2_EMU_FORMATS  offered formats, in order (mjpeg,yuyv)
//   HEADCAST_V4L2_EMU_SIZES    offered sizes (640x480,1280x720)
//   HEADCAST_V4L2_EMU_CONTROL  control file, re-read on open, poll, DQBUF and every frame
struct EmuConfig {
  std::string source;
  int fps = 30;
  std::vector<uint32_t> formats;
  std::vector<std::pair<int, int>> sizes;
  std::string control_path;
  static EmuConfig from_environment();
};

// The device node path the shim answers for: $HEADCAST_V4L2_EMU_DEVICE or /dev/video-emu.
std::string emulated_device_path();

// Lock-free checks for the interposers, which run on every open/read/close/poll/ioctl of
// the whole process and must pass everything else through at once.
bool is_emulated_fd(int fd);
bool any_emulated_fd();

class Device {
 public:
  static Device& instance();  // never destroyed: its thread may outlive static destructors

  int open(int flags);  // returns the new fd or -1 with errno
  int close(int fd);
  int ioctl(int fd, unsigned long request, void* arg);
  void* mmap(void* addr, size_t length, int prot, int flags, int fd, off_t offset);
  ssize_t read(int fd, void* buf, size_t count);
  // Poll support: re-reads the control file; true if `fd` is dead (unplugged).
  bool poll_prepare(int fd);
  short poll_result(int fd, short events, short revents);
  int control(const char* command);
  // Frames the timer has made since streaming started (its next sequence number), so
  // tests can wait for "n frames have passed" instead of sleeping.
  uint32_t frames_made();

 private:
  struct Handle {
    uint64_t generation = 0;
    bool signaled = false;  // the eventfd counter is non-zero
  };
  struct Buffer {
    size_t offset = 0, length = 0;
    enum State { User, Queued, Done } state = User;
    uint32_t bytesused = 0, sequence = 0;
    timeval timestamp{};
  };
  Device() = default;

  // All private functions expect mutex_ to be held.
  bool dead(int fd) const;
  void signal(int fd);
  void unsignal(int fd);
  void apply_control(const ControlState& next);
  void refresh_control();
  void start_timer(std::unique_lock<std::mutex>& lock);
  void stop_timer(std::unique_lock<std::mutex>& lock);
  void timer_loop(uint64_t generation);
  void deliver(std::vector<uint8_t>& bytes, uint32_t sequence);
  void free_buffers();
  bool nonblocking(int fd) const;

  int do_ioctl(int fd, unsigned long request, void* arg, std::unique_lock<std::mutex>& lock);
  int querycap(v4l2_capability* cap);
  int enum_fmt(v4l2_fmtdesc* desc);
  int try_fmt(v4l2_format* fmt);
  int enum_framesizes(v4l2_frmsizeenum* e);
  int enum_frameintervals(v4l2_frmivalenum* e);
  int get_parm(v4l2_streamparm* p);
  int set_parm(v4l2_streamparm* p);
  int reqbufs(int fd, v4l2_requestbuffers* req);
  int querybuf(v4l2_buffer* b);
  int qbuf(int fd, v4l2_buffer* b);
  int dqbuf(int fd, v4l2_buffer* b, std::unique_lock<std::mutex>& lock);
  int streamon(int fd, std::unique_lock<std::mutex>& lock);
  int streamoff(int fd, std::unique_lock<std::mutex>& lock);
  void fill_buffer_info(uint32_t index, v4l2_buffer* b) const;

  mutable std::mutex mutex_;
  std::condition_variable changed_;  // buffer done, streaming stopped, unplugged
  EmuConfig config_;
  std::map<int, Handle> handles_;
  uint64_t generation_ = 1;  // bumped by unplug: older handles are dead
  ControlState control_;
  ControlFile control_file_;

  v4l2_pix_format format_{};
  int fps_ = 30;

  int owner_ = -1;  // the handle that holds the buffers
  int memfd_ = -1;
  uint8_t* memory_ = nullptr;
  size_t memory_size_ = 0;
  std::vector<Buffer> buffers_;
  std::deque<uint32_t> queued_, done_;
  bool streaming_ = false;

  int reader_ = -1;  // the handle using read() instead of buffers
  std::vector<uint8_t> read_frame_;
  bool read_ready_ = false;

  std::thread timer_;
  std::condition_variable timer_wake_;
  bool timer_stop_ = false;
  uint32_t sequence_ = 0;
  FrameSynth synth_;  // used by the timer thread only, while it runs
};

}  // namespace headcast::v4l2emu
