#pragma once
// The daemon's counters as one message: GetStats answers it, and --metrics renders the
// same message in Prometheus text format, so the two can never disagree.
#include <string>

#include "headcast/v1/headcast.pb.h"
#include "service/daemon_stats.h"

namespace headcast::service {

void fill_stats(const DaemonStats& stats, const std::string& source, v1::Stats* out);

// Prometheus text exposition (version 0.0.4) of `stats`: every numeric field of
// v1::Stats as headcast_<field> (counters get _total), the refusal map as
// headcast_frames_refused_total{way="push",reason="too_large"}, and the source as an
// info metric.
std::string prometheus_text(const v1::Stats& stats);

}  // namespace headcast::service
