// --metrics: the GetStats message in Prometheus text, and the HTTP endpoint serving it.
#include <arpa/inet.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include "service/metrics_server.h"
#include "service/stats_report.h"

namespace headcast::service {
namespace {

TEST(PrometheusText, EveryCounterOfGetStatsWithTypesAndRefusalLabels) {
  DaemonStats s;
  s.frames_captured = 1234;
  s.subscribers = 7;
  s.exceptions_caught = 3;
  s.push_refusals.count(capture::Refusal::kTooLarge);
  s.push_refusals.count(capture::Refusal::kTooLarge);
  s.camera_ok = true;
  v1::Stats msg;
  fill_stats(s, "file:\"clip\".avi", &msg);
  const std::string text = prometheus_text(msg);
  EXPECT_NE(
      text.find(
          "# TYPE headcast_frames_captured_total counter\nheadcast_frames_captured_total 1234\n"),
      std::string::npos)
      << text;
  EXPECT_NE(text.find("# TYPE headcast_subscribers gauge\nheadcast_subscribers 7\n"),
            std::string::npos);
  EXPECT_NE(text.find("headcast_exceptions_caught_total 3\n"), std::string::npos);
  EXPECT_NE(text.find("headcast_frames_refused_total{way=\"push\",reason=\"too_large\"} 2\n"),
            std::string::npos);
  EXPECT_NE(text.find("headcast_frames_refused_total{way=\"push\",reason=\"corrupt\"} 0\n"),
            std::string::npos);
  EXPECT_NE(text.find("headcast_camera_ok 1\n"), std::string::npos);
  EXPECT_NE(text.find("headcast_source_info{source=\"file:\\\"clip\\\".avi\"} 1\n"),
            std::string::npos)
      << text;
  // One line per numeric field of Stats: the twin of GetStats misses nothing.
  const auto* d = v1::Stats::descriptor();
  for (int i = 0; i < d->field_count(); ++i) {
    if (!d->field(i)->is_map() &&
        d->field(i)->type() != google::protobuf::FieldDescriptor::TYPE_STRING) {
      EXPECT_NE(text.find("headcast_" + d->field(i)->name()), std::string::npos)
          << d->field(i)->name();
    }
  }
}

std::string http_get(int port, const std::string& path) {
  const int fd = socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_port = htons(static_cast<uint16_t>(port));
  inet_pton(AF_INET, "127.0.0.1", &a.sin_addr);
  if (connect(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0) {
    close(fd);
    return "";
  }
  const std::string req = "GET " + path + " HTTP/1.1\r\nHost: x\r\n\r\n";
  send(fd, req.data(), req.size(), 0);
  std::string out;
  char buf[4096];
  for (ssize_t n; (n = recv(fd, buf, sizeof buf, 0)) > 0;) out.append(buf, static_cast<size_t>(n));
  close(fd);
  return out;
}

TEST(MetricsServer, ServesTheTextOnGetMetricsAnd404Otherwise) {
  int renders = 0;
  MetricsServer server("127.0.0.1:0", [&] {
    ++renders;
    return std::string("headcast_up 1\n");
  });
  ASSERT_GT(server.port(), 0);
  const std::string ok = http_get(server.port(), "/metrics");
  EXPECT_EQ(ok.rfind("HTTP/1.1 200 OK\r\n", 0), 0u) << ok;
  EXPECT_NE(ok.find("Content-Type: text/plain; version=0.0.4"), std::string::npos);
  EXPECT_NE(ok.find("\r\n\r\nheadcast_up 1\n"), std::string::npos);
  EXPECT_EQ(http_get(server.port(), "/").rfind("HTTP/1.1 404", 0), 0u);
  EXPECT_EQ(renders, 1);
  EXPECT_THROW(MetricsServer("not-an-address", [] { return std::string(); }), std::exception);
}

// The metrics endpoint takes addresses as --listen and --http do (service/listen_address):
// a host name, and a clear error for a port that another process holds.
TEST(MetricsServer, TakesHostNamesAndSaysWhenThePortIsInUse) {
  const auto render = [] { return std::string("headcast_up 1\n"); };
  MetricsServer named("localhost:0", render);  // 127.0.0.1 or ::1, as the resolver orders them
  EXPECT_GT(named.port(), 0);
  MetricsServer first("127.0.0.1:0", render);
  ASSERT_GT(first.port(), 0);
  EXPECT_NE(http_get(first.port(), "/metrics").find("headcast_up 1"), std::string::npos);
  try {
    MetricsServer second("127.0.0.1:" + std::to_string(first.port()), render);
    FAIL() << "a second metrics server bound the same port";
  } catch (const std::exception& e) {
    EXPECT_NE(std::string(e.what()).find("--metrics: cannot listen on '127.0.0.1:"),
              std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("address in use"), std::string::npos) << e.what();
  }
  try {
    MetricsServer bad("9464", render);
    FAIL() << "an address without a port was taken";
  } catch (const std::exception& e) {
    EXPECT_STREQ(e.what(), "--metrics '9464': expected host:port");
  }
}

}  // namespace
}  // namespace headcast::service
