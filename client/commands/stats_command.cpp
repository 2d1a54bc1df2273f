// headcast stats ADDR [--json]: a headcastd's counters (GetStats) for an operator: frames,
// sessions, versions, subscribers and delivery latency.
#include <CLI/CLI.hpp>
#include <cstdio>
#include <nlohmann/json.hpp>

#include "client/command_registry.h"
#include "client/commands/grpc_client.h"
#include "core/common/error.h"
#include "headcast/v1/headcast.grpc.pb.h"

namespace headcast::cli {
namespace {

namespace v1 = headcast::v1;

struct StatsOptions {
  std::string address;
  bool json = false;
  wire::ClientOptions client;
};

nlohmann::ordered_json stats_json(const v1::Stats& s) {
  return {{"source", s.source()},
          {"frames_captured", s.frames_captured()},
          {"frames_tracked", s.frames_tracked()},
          {"frames_dropped", s.frames_dropped()},
          {"frames_pushed", s.frames_pushed()},
          {"frames_rejected", s.frames_rejected()},
          {"sessions_started", s.sessions_started()},
          {"sessions_finished", s.sessions_finished()},
          {"versions_published", s.versions_published()},
          {"reconstructions", s.reconstructions()},
          {"jobs_superseded", s.jobs_superseded()},
          {"subscribers", s.subscribers()},
          {"updates_sent", s.updates_sent()},
          {"versions_skipped", s.versions_skipped()},
          {"update_latency_p50_ms", s.update_latency_p50_ms()},
          {"update_latency_p99_ms", s.update_latency_p99_ms()},
          {"first_mesh_latency_ms", s.first_mesh_latency_ms()}};
}

void print_text(const v1::Stats& s) {
  auto n = [](uint64_t v) { return static_cast<unsigned long long>(v); };
  std::printf("source       %s\n", s.source().c_str());
  std::printf(
      "frames       %llu captured, %llu tracked, %llu dropped (tracker busy); pushed %llu, refused "
      "%llu\n",
      n(s.frames_captured()), n(s.frames_tracked()), n(s.frames_dropped()), n(s.frames_pushed()),
      n(s.frames_rejected()));
  std::printf("sessions     %llu started, %llu finished\n", n(s.sessions_started()),
              n(s.sessions_finished()));
  std::printf("avatars      %llu versions published, %llu reconstructions, %llu jobs superseded\n",
              n(s.versions_published()), n(s.reconstructions()), n(s.jobs_superseded()));
  std::printf("subscribers  %u now; %llu updates sent, %llu versions skipped (slow clients)\n",
              s.subscribers(), n(s.updates_sent()), n(s.versions_skipped()));
  if (s.updates_sent() > 0)
    std::printf(
        "latency      update p50 %.1f ms, p99 %.1f ms (version ready -> written to the stream)\n",
        s.update_latency_p50_ms(), s.update_latency_p99_ms());
  if (s.sessions_started() > 0)
    std::printf("first mesh   %.0f ms after the first good frontal frame (last session)\n",
                s.first_mesh_latency_ms());
}

void run_stats(const StatsOptions& o) {
  auto stub = v1::Headcast::NewStub(wire::make_channel(o.address, o.client));
  v1::Stats s;
  const grpc::Status status = stub->GetStats(unary_context(o.client).get(), {}, &s);
  if (!status.ok()) throw Error(grpc_error("stats", status, o.client));
  if (o.json)
    std::printf("%s\n", stats_json(s).dump().c_str());
  else
    print_text(s);
}

CommandRegistrar registrar([](CLI::App& app) {
  auto o = std::make_shared<StatsOptions>();
  auto* cmd = app.add_subcommand(
      "stats", "A headcastd's counters: frames, sessions, versions, subscribers, latency");
  cmd->add_option("address", o->address, "headcastd address, host:port")->required();
  cmd->add_flag("--json", o->json, "One JSON object with the GetStats fields");
  add_client_options(cmd, o->client);
  cmd->callback([o] { run_stats(*o); });
});

}  // namespace
}  // namespace headcast::cli
