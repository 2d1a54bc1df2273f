// headcast sessions ADDR [--reset [ID]] [--finalise [ID]] [--json]: an operator's view of a
// headcastd's kiosk sessions (ListSessions: the live one and the last 32 finished), and the
// two controls: --finalise ends the live session now (its avatar is written), --reset
// discards it. The daemon acts on its live session; an ID, when given, must be that one,
// so a command typed for one person never ends the next person's session.
#include <CLI/CLI.hpp>
#include <cstdio>
#include <ctime>
#include <nlohmann/json.hpp>

#include "client/command_registry.h"
#include "client/commands/grpc_client.h"
#include "core/common/error.h"
#include "headcast/v1/headcast.grpc.pb.h"

namespace headcast::cli {
namespace {

namespace v1 = headcast::v1;

struct SessionsOptions {
  std::string address, reset, finalise;
  bool do_reset = false, do_finalise = false, json = false;
  wire::ClientOptions client;
};

std::string utc(int64_t unix_ms) {
  if (unix_ms <= 0) return "-";
  const std::time_t t = static_cast<std::time_t>(unix_ms / 1000);
  std::tm tm{};
  gmtime_r(&t, &tm);
  char text[32];
  std::strftime(text, sizeof text, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return text;
}

std::string state_name(v1::SessionState s) {
  switch (s) {
    case v1::LIVE:
      return "live";
    case v1::FINISHED:
      return "finished";
    case v1::DISCARDED:
      return "discarded";
    default:
      return "?";
  }
}

nlohmann::ordered_json session_json(const v1::SessionInfo& s) {
  return {{"session", s.session_id()},
          {"state", state_name(s.state())},
          {"started_unix_ms", s.started_unix_ms()},
          {"ended_unix_ms", s.ended_unix_ms()},
          {"mesh_version", s.mesh_version()},
          {"texture_version", s.texture_version()},
          {"slots_filled", s.slots_filled()},
          {"glb_path", s.glb_path()}};
}

void print_session(const v1::SessionInfo& s) {
  std::printf("%-22s %-9s %-20s %-20s %5llu %5llu %3d/3  %s\n", s.session_id().c_str(),
              state_name(s.state()).c_str(), utc(s.started_unix_ms()).c_str(),
              utc(s.ended_unix_ms()).c_str(), static_cast<unsigned long long>(s.mesh_version()),
              static_cast<unsigned long long>(s.texture_version()), s.slots_filled(),
              s.glb_path().empty() ? "-" : s.glb_path().c_str());
}

v1::ListSessionsResponse list(v1::Headcast::Stub& stub, const SessionsOptions& o) {
  v1::ListSessionsResponse r;
  const grpc::Status s = stub.ListSessions(unary_context(o.client).get(), {}, &r);
  if (!s.ok()) throw Error(grpc_error("sessions", s, o.client));
  return r;
}

// The live session, checked against the ID the operator typed (if any).
void check_live(v1::Headcast::Stub& stub, const SessionsOptions& o, const std::string& id,
                const char* what) {
  if (id.empty()) return;
  const v1::ListSessionsResponse sessions = list(stub, o);
  for (const v1::SessionInfo& s : sessions.sessions())
    if (s.state() == v1::LIVE) {
      if (s.session_id() != id)
        throw Error(std::string(what) + ": '" + id + "' is not the live session (that is '" +
                    s.session_id() + "')");
      return;
    }
  throw Error(std::string(what) + ": no live session (a finished session cannot be changed)");
}

void print_result(const SessionsOptions& o, const char* done, const v1::SessionInfo& s) {
  if (o.json) {
    nlohmann::ordered_json j = session_json(s);
    j["action"] = done;
    std::printf("%s\n", j.dump().c_str());
  } else {
    std::printf("%s %s (%s)%s%s\n", done, s.session_id().c_str(), state_name(s.state()).c_str(),
                s.glb_path().empty() ? "" : ", avatar ", s.glb_path().c_str());
  }
}

void run_sessions(const SessionsOptions& o) {
  if (o.do_reset && o.do_finalise)
    throw Error("sessions: --reset and --finalise exclude each other");
  auto stub = v1::Headcast::NewStub(wire::make_channel(o.address, o.client));
  if (o.do_finalise || o.do_reset) {
    const char* what = o.do_reset ? "reset" : "finalise";
    check_live(*stub, o, o.do_reset ? o.reset : o.finalise, what);
    v1::SessionInfo info;
    const auto ctx =
        unary_context(o.client, std::chrono::seconds(30));  // finalising waits for the avatar
    const grpc::Status s = o.do_reset ? stub->ResetSession(ctx.get(), {}, &info)
                                      : stub->FinaliseSession(ctx.get(), {}, &info);
    if (!s.ok()) throw Error(grpc_error(what, s, o.client));
    print_result(o, o.do_reset ? "reset" : "finalised", info);
    return;
  }
  const v1::ListSessionsResponse r = list(*stub, o);
  if (o.json) {
    nlohmann::ordered_json j = {{"sessions", nlohmann::ordered_json::array()}};
    for (const v1::SessionInfo& s : r.sessions()) j["sessions"].push_back(session_json(s));
    std::printf("%s\n", j.dump().c_str());
    return;
  }
  if (r.sessions().empty()) {
    std::printf("no sessions yet (nobody has been in front of the camera)\n");
    return;
  }
  std::printf("%-22s %-9s %-20s %-20s %5s %5s %5s  %s\n", "session", "state", "started", "ended",
              "mesh", "tex", "views", "avatar");
  for (const v1::SessionInfo& s : r.sessions()) print_session(s);
}

CommandRegistrar registrar([](CLI::App& app) {
  auto o = std::make_shared<SessionsOptions>();
  auto* cmd = app.add_subcommand(
      "sessions",
      "List a headcastd's sessions; end (--finalise) or discard (--reset) the live one");
  cmd->add_option("address", o->address, "headcastd address, host:port")->required();
  cmd->add_option("--finalise", o->finalise,
                  "End the live session now and write its avatar (ID: only if it is that one)")
      ->expected(0, 1);
  cmd->add_option("--reset", o->reset, "Discard the live session (ID: only if it is that one)")
      ->expected(0, 1);
  cmd->add_flag("--json", o->json, "JSON: {\"sessions\":[{\"session\",\"state\",...}]}");
  add_client_options(cmd, o->client);
  cmd->callback([o, cmd] {
    // A bare --finalise / --reset (no ID) leaves its string empty but still counts.
    o->do_finalise = cmd->count("--finalise") > 0;
    o->do_reset = cmd->count("--reset") > 0;
    run_sessions(*o);
  });
});

}  // namespace
}  // namespace headcast::cli
