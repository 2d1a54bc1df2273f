#pragma once
// Operator-readable log lines on stderr: "2026-12-13T02:38:50.123Z headcastd INFO: ...".
// UTC with milliseconds, so lines from a kiosk can be matched with client logs. One
// fprintf per line: lines from different threads never interleave.
#include <cstdarg>
#include <cstdio>

namespace headcast::service {

enum class LogLevel { kDebug, kInfo, kWarn, kError };

void set_log_level(LogLevel level);
// The name after the time stamp (default "headcastd"; the relay says "headcast-relay").
void set_log_program(const char* name);
// gRPC's own messages (e.g. "E1217 12:00:00.000 ... Handshake failed") as our lines, at
// the matching level, instead of gRPC's own format on stderr.
void route_grpc_log();
// FFmpeg's messages (OpenCV's network and file readers), warnings and errors only, as
// WARN lines, at most a few per minute.
void route_ffmpeg_log();
void log(LogLevel level, const char* format, ...) __attribute__((format(printf, 2, 3)));

#define HC_LOG_INFO(...) ::headcast::service::log(::headcast::service::LogLevel::kInfo, __VA_ARGS__)
#define HC_LOG_WARN(...) ::headcast::service::log(::headcast::service::LogLevel::kWarn, __VA_ARGS__)
#define HC_LOG_ERROR(...) ::headcast::service::log(::headcast::service::LogLevel::kError, __VA_ARGS__)
#define HC_LOG_DEBUG(...) ::headcast::service::log(::headcast::service::LogLevel::kDebug, __VA_ARGS__)

}  // namespace headcast::service
