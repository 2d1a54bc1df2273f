// The object store bucket written on plain JetStream must have NATS's own layout (ADR-20),
// so that the nats CLI and the Go / Python clients read what the kiosks store.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "service/nats/fleet_subjects.h"
#include "service/nats/nats_connection.h"
#include "service/nats/object_store.h"
#include "tests/fleet/fleet_support.h"

namespace headcast::fleet_test {
namespace {

std::string b64(const std::string& s) {
  return fleet::ObjectStore::base64url(reinterpret_cast<const uint8_t*>(s.data()), s.size());
}

TEST(ObjectStoreNames, Base64UrlAsGoEncodesThem) {
  // References from Go's base64.URLEncoding (RFC 4648 §5 with padding).
  EXPECT_EQ(b64(""), "");
  EXPECT_EQ(b64("f"), "Zg==");
  EXPECT_EQ(b64("fo"), "Zm8=");
  EXPECT_EQ(b64("foo"), "Zm9v");
  EXPECT_EQ(b64("kiosk-a/20261217-180113-1.glb"), "a2lvc2stYS8yMDI2MTIxNy0xODAxMTMtMS5nbGI=");
  EXPECT_EQ(b64("\xfb\xff\xfe"), "-__-");  // the two URL-safe letters
}

TEST(ObjectStore, StoresAndReadsBackInTheNatsObjectStoreLayout) {
  if (!nats_server_installed()) GTEST_SKIP() << "nats-server is not installed (scripts/setup.sh)";
  NatsServer nats;
  ASSERT_TRUE(nats.wait_ready(std::chrono::seconds(20)));
  fleet::NatsOptions o;
  o.url = nats.url();
  fleet::NatsConnection c(o, nullptr);
  ASSERT_TRUE(c.connected());
  fleet::ObjectStore store(c.js(), "glbs", 60);
  std::vector<uint8_t> bytes(300 * 1024 + 17);  // three chunks, the last one short
  for (size_t i = 0; i < bytes.size(); ++i) bytes[i] = static_cast<uint8_t>(i * 7 + 3);
  EXPECT_FALSE(store.get("k/none.glb").has_value());
  store.put("k/s.glb", bytes);
  const auto back = store.get("k/s.glb");
  ASSERT_TRUE(back.has_value());
  EXPECT_EQ(*back, bytes);

  // The metadata as the Go client reads it, on $O.<bucket>.M.<base64url(name)>.
  natsMsg* m = nullptr;
  jsErrCode jerr{};
  ASSERT_EQ(js_GetLastMsg(&m, c.js(), "OBJ_glbs", ("$O.glbs.M." + b64("k/s.glb")).c_str(), nullptr,
                          &jerr),
            NATS_OK);
  const auto info =
      nlohmann::json::parse(std::string(natsMsg_GetData(m), natsMsg_GetDataLength(m)));
  natsMsg_Destroy(m);
  EXPECT_EQ(info["name"], "k/s.glb");
  EXPECT_EQ(info["bucket"], "glbs");
  EXPECT_EQ(info["size"], bytes.size());
  EXPECT_EQ(info["chunks"], 3);
  EXPECT_EQ(info["options"]["max_chunk_size"], 128 * 1024);
  EXPECT_EQ(info["digest"].get<std::string>().rfind("SHA-256=", 0), 0u);

  // A digest of a known input: SHA-256("abc") in base64url.
  fleet::ObjectStore abc_store(c.js(), "glbs", 60);
  abc_store.put("abc", {'a', 'b', 'c'});
  ASSERT_EQ(
      js_GetLastMsg(&m, c.js(), "OBJ_glbs", ("$O.glbs.M." + b64("abc")).c_str(), nullptr, &jerr),
      NATS_OK);
  const auto abc = nlohmann::json::parse(std::string(natsMsg_GetData(m), natsMsg_GetDataLength(m)));
  natsMsg_Destroy(m);
  EXPECT_EQ(abc["digest"], "SHA-256=ungWv48Bz-pBQUDeXa4iI7ADYaOWF3qctBD_YfIAFa0=");

  // A newer version of a name replaces the older one (rollup).
  store.put("k/s.glb", {1, 2, 3});
  EXPECT_EQ(*store.get("k/s.glb"), (std::vector<uint8_t>{1, 2, 3}));
}

}  // namespace
}  // namespace headcast::fleet_test
