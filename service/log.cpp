#include "service/log.h"

#include <atomic>
#include <chrono>
#include <ctime>

namespace headcast::service {
namespace {
std::atomic<int> g_level{static_cast<int>(LogLevel::kInfo)};
const char* name(LogLevel l) {
  switch (l) {
    case LogLevel::kDebug: return "DEBUG";
    case LogLevel::kInfo: return "INFO";
    case LogLevel::kWarn: return "WARN";
    case LogLevel::kError: return "ERROR";
  }
  return "?";
}
}  // namespace

void set_log_level(LogLevel level) { g_level = static_cast<int>(level); }

namespace {
std::atomic<const char*> g_program{"headcastd"};
}
void set_log_program(const char* name) { g_program = name; }

void log(LogLevel level, const char* format, ...) {
  if (static_cast<int>(level) < g_level) return;
  const auto now = std::chrono::system_clock::now();
  const std::time_t t = std::chrono::system_clock::to_time_t(now);
  const int ms = static_cast<int>(
      std::chrono::duration_cast<std::chrono::milliseconds>(now.time_since_epoch()).count() % 1000);
  std::tm tm{};
  gmtime_r(&t, &tm);
  char stamp[32];
  std::strftime(stamp, sizeof stamp, "%Y-%m-%dT%H:%M:%S", &tm);
  char message[1024];
  va_list args;
  va_start(args, format);
  std::vsnprintf(message, sizeof message, format, args);
  va_end(args);
  std::fprintf(stderr, "%s.%03dZ %s %s: %s\n", stamp, ms, g_program.load(), name(level), message);
}

}  // namespace headcast::service
