#include "service/nats/object_store.h"

#include <openssl/sha.h>

#include <chrono>
#include <ctime>
#include <memory>
#include <mutex>
#include <nlohmann/json.hpp>
#include <random>

#include "core/common/error.h"
#include "service/nats/nats_connection.h"

namespace headcast::fleet {
namespace {

constexpr size_t kChunkBytes = 128 * 1024;  // the Go client's default chunk size

std::string meta_subject(const std::string& bucket, const std::string& name) {
  return "$O." + bucket + ".M." +
         ObjectStore::base64url(reinterpret_cast<const uint8_t*>(name.data()), name.size());
}

std::string digest(const uint8_t* data, size_t n) {
  uint8_t sha[SHA256_DIGEST_LENGTH];
  SHA256(data, n, sha);
  return "SHA-256=" + ObjectStore::base64url(sha, sizeof sha);
}

// A NUID-like unique token (22 characters of [0-9A-Za-z]); libnats 3.4 does not export its own.
std::string random_nuid() {
  static const char* abc = "0123456789ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz";
  static std::mutex mutex;
  static std::mt19937_64 rng{std::random_device{}()};
  std::lock_guard<std::mutex> lock(mutex);
  std::string out(22, '0');
  for (char& c : out) c = abc[rng() % 62];
  return out;
}

std::string rfc3339_now() {
  const std::time_t t = std::time(nullptr);
  std::tm tm{};
  gmtime_r(&t, &tm);
  char out[32];
  std::strftime(out, sizeof out, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return out;
}

struct MsgDeleter {
  void operator()(natsMsg* m) const { natsMsg_Destroy(m); }
};
using MsgPtr = std::unique_ptr<natsMsg, MsgDeleter>;

void publish(jsCtx* js, natsMsg* msg, const char* what) {
  jsPubAck* ack = nullptr;
  jsErrCode jerr = static_cast<jsErrCode>(0);
  const natsStatus s = js_PublishMsg(&ack, js, msg, nullptr, &jerr);
  jsPubAck_Destroy(ack);
  if (s != NATS_OK)
    throw Error(nats_error(s, what) +
                (jerr ? " (JetStream error " + std::to_string(jerr) + ")" : ""));
}

}  // namespace

std::string ObjectStore::base64url(const uint8_t* data, size_t n) {
  static const char* abc = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789-_";
  std::string out;
  for (size_t i = 0; i < n; i += 3) {
    const uint32_t v = (uint32_t{data[i]} << 16) | (i + 1 < n ? uint32_t{data[i + 1]} << 8 : 0) |
                       (i + 2 < n ? uint32_t{data[i + 2]} : 0);
    out += abc[(v >> 18) & 63];
    out += abc[(v >> 12) & 63];
    out += i + 1 < n ? abc[(v >> 6) & 63] : '=';
    out += i + 2 < n ? abc[v & 63] : '=';
  }
  return out;
}

ObjectStore::ObjectStore(jsCtx* js, std::string bucket, int64_t ttl_s)
    : js_(js), bucket_(std::move(bucket)), stream_("OBJ_" + bucket_), ttl_s_(ttl_s) {
  if (!is_subject_token(bucket_))
    throw Error("object store bucket '" + bucket_ + "': use letters, digits, - and _");
}

void ObjectStore::ensure_stream() {
  jsStreamInfo* si = nullptr;
  jsErrCode jerr = static_cast<jsErrCode>(0);
  if (js_GetStreamInfo(&si, js_, stream_.c_str(), nullptr, &jerr) == NATS_OK) {
    jsStreamInfo_Destroy(si);
    return;
  }
  const std::string chunks = "$O." + bucket_ + ".C.>", meta = "$O." + bucket_ + ".M.>";
  const char* subjects[] = {chunks.c_str(), meta.c_str()};
  jsStreamConfig sc;
  jsStreamConfig_Init(&sc);
  sc.Name = stream_.c_str();
  sc.Subjects = subjects;
  sc.SubjectsLen = 2;
  sc.Storage = js_FileStorage;
  sc.Discard = js_DiscardNew;
  sc.MaxAge = ttl_s_ * 1000000000LL;
  sc.AllowRollup = true;
  sc.AllowDirect = true;
  jerr = static_cast<jsErrCode>(0);
  const natsStatus s = js_AddStream(&si, js_, &sc, nullptr, &jerr);
  jsStreamInfo_Destroy(si);
  if (s != NATS_OK && jerr != JSStreamNameExistErr)
    throw Error(nats_error(s, ("creating object store bucket '" + bucket_ + "'").c_str()));
}

void ObjectStore::put(const std::string& name, const std::vector<uint8_t>& bytes) {
  ensure_stream();
  const std::string nuid = random_nuid();
  const std::string chunk_subject = "$O." + bucket_ + ".C." + nuid;
  size_t chunks = 0;
  for (size_t off = 0; off < bytes.size(); off += kChunkBytes, ++chunks) {
    natsMsg* m = nullptr;
    const size_t n = std::min(kChunkBytes, bytes.size() - off);
    if (natsMsg_Create(&m, chunk_subject.c_str(), nullptr,
                       reinterpret_cast<const char*>(bytes.data() + off),
                       static_cast<int>(n)) != NATS_OK)
      throw Error("NATS: cannot make a message");
    MsgPtr guard(m);
    publish(js_, m, "object chunk");
  }
  const nlohmann::json info = nlohmann::json::object(
      {{"name", name},
       {"description", ""},
       {"headers", nlohmann::json::object()},
       {"options", nlohmann::json::object({{"max_chunk_size", kChunkBytes}})},
       {"bucket", bucket_},
       {"nuid", nuid},
       {"size", bytes.size()},
       {"mtime", rfc3339_now()},
       {"chunks", chunks},
       {"digest", digest(bytes.data(), bytes.size())}});
  const std::string text = info.dump();
  natsMsg* m = nullptr;
  if (natsMsg_Create(&m, meta_subject(bucket_, name).c_str(), nullptr, text.data(),
                     static_cast<int>(text.size())) != NATS_OK)
    throw Error("NATS: cannot make a message");
  MsgPtr guard(m);
  natsMsgHeader_Set(m, "Nats-Rollup",
                    "sub");  // the newest metadata of this name replaces the older ones
  publish(js_, m, "object metadata");
  // The older versions' chunks stay until the bucket's TTL expires them (the Go client
  // purges them; here one avatar is written once per session, so it does not matter).
}

std::optional<std::vector<uint8_t>> ObjectStore::get(const std::string& name, int64_t timeout_ms) {
  natsMsg* meta_msg = nullptr;
  jsErrCode jerr = static_cast<jsErrCode>(0);
  natsStatus s = js_GetLastMsg(&meta_msg, js_, stream_.c_str(), meta_subject(bucket_, name).c_str(),
                               nullptr, &jerr);
  if (s == NATS_NOT_FOUND || jerr == JSNoMessageFoundErr || jerr == JSStreamNotFoundErr)
    return std::nullopt;
  if (s != NATS_OK) throw Error(nats_error(s, ("reading object '" + name + "'").c_str()));
  MsgPtr meta_guard(meta_msg);
  nlohmann::json info;
  try {
    info = nlohmann::json::parse(
        std::string(natsMsg_GetData(meta_msg), natsMsg_GetDataLength(meta_msg)));
  } catch (const std::exception& e) {
    throw Error("object '" + name + "': unreadable metadata: " + e.what());
  }
  if (info.value("deleted", false)) return std::nullopt;
  const std::string nuid = info.value("nuid", "");
  const size_t size = info.value("size", size_t{0}), chunks = info.value("chunks", size_t{0});
  std::vector<uint8_t> out;
  out.reserve(size);
  if (chunks > 0) {
    jsSubOptions so;
    jsSubOptions_Init(&so);
    so.Stream = stream_.c_str();
    so.Ordered = true;
    natsSubscription* sub = nullptr;
    const std::string subject = "$O." + bucket_ + ".C." + nuid;
    s = js_SubscribeSync(&sub, js_, subject.c_str(), nullptr, &so, &jerr);
    if (s != NATS_OK) throw Error(nats_error(s, ("reading object '" + name + "'").c_str()));
    struct Unsub {
      natsSubscription* s;
      ~Unsub() {
        natsSubscription_Unsubscribe(s);
        natsSubscription_Destroy(s);
      }
    } unsub{sub};
    for (size_t i = 0; i < chunks; ++i) {
      natsMsg* m = nullptr;
      s = natsSubscription_NextMsg(&m, sub, timeout_ms);
      if (s != NATS_OK)
        throw Error(nats_error(s, ("reading a chunk of object '" + name + "'").c_str()));
      MsgPtr guard(m);
      const auto* d = reinterpret_cast<const uint8_t*>(natsMsg_GetData(m));
      out.insert(out.end(), d, d + natsMsg_GetDataLength(m));
    }
  }
  if (out.size() != size)
    throw Error("object '" + name + "': " + std::to_string(out.size()) +
                " bytes, its metadata says " + std::to_string(size));
  if (info.value("digest", "") != digest(out.data(), out.size()))
    throw Error("object '" + name + "': digest mismatch");
  return out;
}

}  // namespace headcast::fleet
