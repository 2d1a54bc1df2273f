#include "service/error_boundary.h"

#include <cxxabi.h>

#include <cstdlib>
#include <typeinfo>

#include "service/log.h"

namespace headcast::service {
namespace {

std::string demangle(const char* name) {
  int status = 0;
  char* readable = abi::__cxa_demangle(name, nullptr, nullptr, &status);
  std::string out = status == 0 && readable ? readable : name;
  std::free(readable);
  return out;
}

}  // namespace

std::string describe_exception(std::exception_ptr e) {
  try {
    std::rethrow_exception(e);
  } catch (const std::exception& x) {
    std::string what = x.what();
    if (what.size() > 300)
      what = what.substr(0, 300) + "...";  // cv::Exception carries a whole backtrace
    for (char& c : what)
      if (c == '\n' || c == '\r') c = ' ';
    return demangle(typeid(x).name()) + ": " + what;
  } catch (...) {
    return "unknown exception (not a std::exception)";
  }
}

std::string ErrorBoundary::report(const char* where, std::exception_ptr e) noexcept {
  ++counter_;
  try {
    const std::string text = describe_exception(e);
    const std::string kind = std::string(where) + "|" + text.substr(0, text.find(':'));
    capture::RateLimitedLog* limit = nullptr;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      auto& slot = limits_[kind];
      if (!slot) slot = std::make_unique<capture::RateLimitedLog>(interval_);
      limit = slot.get();
    }
    uint64_t suppressed = 0;
    if (limit->should_log(suppressed))
      HC_LOG_ERROR(
          "%s: caught %s; dropped it and went on%s", where, text.c_str(),
          suppressed
              ? (" (" + std::to_string(suppressed) + " more of this kind not logged)").c_str()
              : "");
    return text;
  } catch (...) {
    return "unknown exception";  // out of memory while reporting: the count is what is left
  }
}

}  // namespace headcast::service
