#include "service/log.h"

#include <grpc/support/log.h>

#include <atomic>
#include <chrono>
#include <cstring>
#include <ctime>
#include <string>

#include "capture/ffmpeg_log.h"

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
// A TLS handshake that failed because one side speaks plaintext reads as OpenSSL noise.
const char* tls_hint(const char* message) {
  if (std::strstr(message, "Handshake failed") &&
      (std::strstr(message, "wrong version number") ||
       std::strstr(message, "WRONG_VERSION_NUMBER") || std::strstr(message, "http request") ||
       std::strstr(message, "HTTP_REQUEST")))
    return " (a plaintext client at a TLS daemon? clients need --tls-ca)";
  return "";
}

void grpc_log_line(gpr_log_func_args* args) {
  const LogLevel level = args->severity == GPR_LOG_SEVERITY_ERROR  ? LogLevel::kError
                         : args->severity == GPR_LOG_SEVERITY_INFO ? LogLevel::kInfo
                                                                   : LogLevel::kDebug;
  log(level, "grpc: %s%s", args->message, tls_hint(args->message));
}

}  // namespace

void route_grpc_log() { gpr_set_log_function(grpc_log_line); }

void route_ffmpeg_log() {
  capture::route_ffmpeg_log(
      [](const std::string& line) { log(LogLevel::kWarn, "ffmpeg: %s", line.c_str()); });
}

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
