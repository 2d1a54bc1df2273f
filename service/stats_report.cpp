#include "service/stats_report.h"

#include <cstdio>
#include <map>
#include <set>

namespace headcast::service {

void fill_stats(const DaemonStats& s, const std::string& source, v1::Stats* r) {
  r->set_frames_captured(s.frames_captured);
  r->set_frames_tracked(s.frames_tracked);
  r->set_frames_dropped(s.frames_dropped);
  r->set_frames_pushed(s.frames_pushed);
  r->set_frames_rejected(s.frames_rejected);
  r->set_sessions_started(s.sessions_started);
  r->set_sessions_finished(s.sessions_finished);
  r->set_versions_published(s.versions_published);
  r->set_reconstructions(s.reconstructions);
  r->set_jobs_superseded(s.jobs_superseded);
  r->set_subscribers(s.subscribers);
  r->set_updates_sent(s.updates_sent);
  r->set_versions_skipped(s.versions_skipped);
  r->set_update_latency_p50_ms(s.update_latency_ms.percentile(0.5));
  r->set_update_latency_p99_ms(s.update_latency_ms.percentile(0.99));
  r->set_first_mesh_latency_ms(s.first_mesh_latency_ms);
  r->set_source(source);
  r->set_nats_connected(s.nats_connected);
  r->set_nats_outages(s.nats_outages);
  auto& refused = *r->mutable_frames_refused_by_reason();
  const capture::DecodeCounts& camera = capture::process_decode_counts();
  for (int i = 1; i < capture::kNumRefusals; ++i) {
    const auto reason = static_cast<capture::Refusal>(i);
    refused[std::string("push/") + capture::refusal_name(reason)] = s.push_refusals.of(reason);
    refused[std::string("camera/") + capture::refusal_name(reason)] = camera.of(reason);
  }
  r->set_exceptions_caught(s.exceptions_caught);
  r->set_avatar_writes_failed(s.avatar_writes_failed);
  r->set_avatars_written(s.avatars_written);
  r->set_avatars_pruned(s.avatars_pruned);
  r->set_temp_files_removed(s.temp_files_removed);
  r->set_avatar_writes_pending(s.avatar_writes_pending);
  r->set_requests_invalid(s.requests_invalid);
  r->set_streams_refused(s.streams_refused);
  r->set_camera_losses(s.camera_losses);
  r->set_camera_ok(s.camera_ok);
  r->set_person_changes(s.person_changes);
  r->set_slot_frames_other_person(s.slot_frames_other_person);
}

namespace {

// Values that go up and down; every other numeric field only grows (a counter).
const std::set<std::string>& gauges() {
  static const std::set<std::string> g = {"subscribers",           "update_latency_p50_ms",
                                          "update_latency_p99_ms", "first_mesh_latency_ms",
                                          "avatar_writes_pending", "camera_ok"};
  return g;
}

std::string escape_label(const std::string& v) {
  std::string out;
  for (const char c : v) {
    if (c == '\\' || c == '"') out += '\\';
    if (c == '\n') {
      out += "\\n";
      continue;
    }
    out += c;
  }
  return out;
}

std::string number(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

}  // namespace

std::string prometheus_text(const v1::Stats& stats) {
  std::string out;
  const auto* d = stats.GetDescriptor();
  const auto* refl = stats.GetReflection();
  for (int i = 0; i < d->field_count(); ++i) {
    const auto* f = d->field(i);
    const std::string name = f->name();
    if (f->is_map()) {  // frames_refused_by_reason: "way/reason" -> count
      out +=
          "# HELP headcast_frames_refused_total Frames refused by the decoder, by way in and "
          "reason.\n";
      out += "# TYPE headcast_frames_refused_total counter\n";
      std::map<std::string, uint64_t> sorted(stats.frames_refused_by_reason().begin(),
                                             stats.frames_refused_by_reason().end());
      for (const auto& [key, value] : sorted) {
        const size_t slash = key.find('/');
        out += "headcast_frames_refused_total{way=\"" + escape_label(key.substr(0, slash)) +
               "\",reason=\"" +
               escape_label(slash == std::string::npos ? "" : key.substr(slash + 1)) + "\"} " +
               std::to_string(value) + "\n";
      }
      continue;
    }
    if (f->type() == google::protobuf::FieldDescriptor::TYPE_STRING) {  // source: an info metric
      out += "# TYPE headcast_" + name + "_info gauge\n";
      out += "headcast_" + name + "_info{" + name + "=\"" +
             escape_label(refl->GetString(stats, f)) + "\"} 1\n";
      continue;
    }
    const bool gauge = gauges().count(name) != 0;
    const std::string metric = "headcast_" + name + (gauge ? "" : "_total");
    std::string value;
    switch (f->cpp_type()) {
      case google::protobuf::FieldDescriptor::CPPTYPE_UINT64:
        value = std::to_string(refl->GetUInt64(stats, f));
        break;
      case google::protobuf::FieldDescriptor::CPPTYPE_UINT32:
        value = std::to_string(refl->GetUInt32(stats, f));
        break;
      case google::protobuf::FieldDescriptor::CPPTYPE_INT64:
        value = std::to_string(refl->GetInt64(stats, f));
        break;
      case google::protobuf::FieldDescriptor::CPPTYPE_INT32:
        value = std::to_string(refl->GetInt32(stats, f));
        break;
      case google::protobuf::FieldDescriptor::CPPTYPE_DOUBLE:
        value = number(refl->GetDouble(stats, f));
        break;
      case google::protobuf::FieldDescriptor::CPPTYPE_BOOL:
        value = refl->GetBool(stats, f) ? "1" : "0";
        break;
      default:
        continue;
    }
    out += "# TYPE " + metric + (gauge ? " gauge\n" : " counter\n");
    out += metric + " " + value + "\n";
  }
  return out;
}

}  // namespace headcast::service
