// The daemon's hand-offs (latest-wins slot, job board) and its config file.
#include <gtest/gtest.h>

#include <fstream>
#include <thread>

#include "core/common/error.h"
#include "service/daemon_config.h"
#include "service/job_board.h"
#include "service/latest_slot.h"

namespace headcast::service {
namespace {

using namespace std::chrono_literals;

TEST(LatestSlot, KeepsOnlyTheNewestValueAndReportsReplacements) {
  LatestSlot<int> s;
  EXPECT_FALSE(s.put(1));
  EXPECT_TRUE(s.put(2));  // 1 was never taken
  EXPECT_EQ(s.take(10ms), 2);
  EXPECT_FALSE(s.take(10ms).has_value());
  std::thread t([&] {
    std::this_thread::sleep_for(20ms);
    s.put(3);
  });
  EXPECT_EQ(s.take(2000ms), 3);  // a waiting reader wakes
  t.join();
  s.close();
  EXPECT_FALSE(s.put(4));
  EXPECT_FALSE(s.take(10ms).has_value());
}

TEST(JobBoard, ANewerJobReplacesThePendingOneOfItsSessionOnly) {
  JobBoard b;
  ReconstructionJob a1{"a", {}, false, false, {}}, a2{"a", {}, false, false, {}}, b1{"b", {}, false, false, {}};
  a1.slots.revision[0] = 1;
  a2.slots.revision[0] = 2;
  ReconstructionJob a_finish = a1;
  a_finish.finish = true;
  EXPECT_FALSE(b.put(a1));
  EXPECT_FALSE(b.put(b1));
  EXPECT_TRUE(b.put(a_finish));
  EXPECT_TRUE(b.put(a2));  // the finish flag survives the replacement
  auto first = b.take(10ms);
  ASSERT_TRUE(first);
  EXPECT_EQ(first->session_id, "a");
  EXPECT_EQ(first->slots.revision[0], 2u);
  EXPECT_TRUE(first->finish);
  EXPECT_EQ(b.take(10ms)->session_id, "b");
  EXPECT_TRUE(b.empty());
}

TEST(DaemonConfig, JsonFileKeysAndErrors) {
  const std::string path = ::testing::TempDir() + "/headcastd_test.json";
  std::ofstream(path) << R"({"listen": "0.0.0.0:6000", "gone_timeout_s": 3.5, "out_dir": "/tmp/x"})";
  DaemonConfig c;
  c.merge_json_file(path);
  EXPECT_EQ(c.listen, "0.0.0.0:6000");
  EXPECT_EQ(c.gone_timeout_s, 3.5);
  EXPECT_EQ(c.out_dir, "/tmp/x");
  std::ofstream(path) << R"({"lisen": "typo"})";
  EXPECT_THROW(c.merge_json_file(path), Error);
  std::ofstream(path) << R"({"gone_timeout_s": "soon"})";
  EXPECT_THROW(c.merge_json_file(path), Error);
  std::ofstream(path) << "{not json";
  EXPECT_THROW(c.merge_json_file(path), Error);
  EXPECT_THROW(c.merge_json_file(path + ".missing"), Error);
  DaemonConfig tls;
  tls.tls_cert = "cert.pem";
  EXPECT_THROW(tls.check(), Error);
  // The shape method: robust-fit by default, any of the six by name, others rejected.
  DaemonConfig m;
  EXPECT_EQ(m.method, "robust-fit");
  EXPECT_NO_THROW(m.check());
  std::ofstream(path) << R"({"method": "regions"})";
  m.merge_json_file(path);
  EXPECT_EQ(m.method, "regions");
  EXPECT_NO_THROW(m.check());
  m.method = "best";
  EXPECT_THROW(m.check(), Error);
}

TEST(DaemonConfig, TokenFileIsTrimmedAndMustNotBeEmpty) {
  const std::string path = ::testing::TempDir() + "/headcastd_token";
  std::ofstream(path) << "  abc123\n";
  EXPECT_EQ(read_token_file(path), "abc123");
  std::ofstream(path) << "\n";
  EXPECT_THROW(read_token_file(path), Error);
}

}  // namespace
}  // namespace headcast::service
