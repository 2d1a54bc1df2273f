#include <gtest/gtest.h>

#include <new>
#include <opencv2/core.hpp>

#include "core/common/error.h"
#include "service/error_boundary.h"

namespace headcast::service {
namespace {

TEST(ErrorBoundary, CatchesEveryKindCountsItAndTellsWhatItWas) {
  std::atomic<uint64_t> caught{0};
  ErrorBoundary b(caught);
  EXPECT_TRUE(b.run("test", [] {}));
  EXPECT_FALSE(b.run("test", [] { throw std::bad_alloc(); }));
  EXPECT_FALSE(b.run("test", [] { throw Error("bad frame"); }));
  EXPECT_FALSE(b.run("test", [] { CV_Error(cv::Error::StsBadArg, "strange frame"); }));
  EXPECT_FALSE(b.run("test", [] { throw 42; }));
  EXPECT_EQ(caught.load(), 4u);
  try {
    throw std::bad_alloc();
  } catch (...) {
    EXPECT_EQ(describe_exception(std::current_exception()), "std::bad_alloc: std::bad_alloc");
  }
  try {
    CV_Error(cv::Error::StsBadArg, "strange frame");
  } catch (...) {
    const std::string d = describe_exception(std::current_exception());
    EXPECT_EQ(d.rfind("cv::Exception: ", 0), 0u) << d;
    EXPECT_NE(d.find("strange frame"), std::string::npos) << d;
  }
  try {
    throw 42;
  } catch (...) {
    EXPECT_EQ(describe_exception(std::current_exception()),
              "unknown exception (not a std::exception)");
  }
}

}  // namespace
}  // namespace headcast::service
