// The DDS adapter for models: IDL conversion round trips, and a real
// publish/subscribe on a private loopback domain where a reader that joins
// after the write still gets the latest version (TRANSIENT_LOCAL, KEEP_LAST 1).
#include <chrono>
#include <cstring>
#include <thread>

#include <gtest/gtest.h>
#include <unistd.h>

#include "server/dds/entity.h"
#include "server/dds/model_codec.h"
#include "solver/core/format_error.h"
#include "solver/model/model_json.h"
#include "tests/support/process.h"
#include "tests/support/sample_model.h"

namespace hv::dds {
namespace {

using hv::testing::RichModel;

TEST(ModelCodecTest, ConversionRoundTripsEveryField) {
  const model::Model m = RichModel();
  IdlModel msg;
  ToIdl(m, &msg);
  EXPECT_EQ(FromIdl(msg.msg(), "sample"), m);
}

TEST(ModelCodecTest, InvalidSampleIsAFormatError) {
  model::Model m = RichModel();
  IdlModel msg;
  ToIdl(m, &msg);
  // What a corrupt or hostile peer could send: an integer outside the enum.
  const int32_t nine = 9;
  std::memcpy(&msg.get()->arcs._buffer[0].kind, &nine, sizeof nine);
  try {
    FromIdl(msg.msg(), "sample");
    FAIL() << "expected FormatError";
  } catch (const FormatError& e) {
    EXPECT_EQ(std::string(e.what()), "sample: /arcs/0/kind: enum value 9 is out of range");
  }
}

TEST(EntityTest, ErrorsNameTheCallAndTheReason) {
  try {
    Entity bad(DDS_RETCODE_BAD_PARAMETER, "dds_create_topic");
    FAIL();
  } catch (const DdsError& e) {
    EXPECT_EQ(std::string(e.what()),
              std::string("dds_create_topic: ") + dds_strretcode(-DDS_RETCODE_BAD_PARAMETER));
  }
}

// A domain of this process's own, so that parallel test runs never meet.
dds_domainid_t PrivateDomain() { return hv::testing::ClaimDomain(100, 100); }

TEST(ModelTopicTest, LateJoiningReaderGetsTheLatestVersion) {
  const dds_domainid_t domain = PrivateDomain();
  Entity dom(dds_create_domain(domain, LoopbackConfigXml().c_str()), "dds_create_domain");
  Entity participant(dds_create_participant(domain, nullptr, nullptr), "dds_create_participant");
  Entity topic(
      dds_create_topic(participant.get(), &hv_msg_Model_desc, "rt/hv/model", nullptr, nullptr),
      "dds_create_topic");
  dds_qos_t* qos = dds_create_qos();
  dds_qset_reliability(qos, DDS_RELIABILITY_RELIABLE, DDS_SECS(1));
  dds_qset_durability(qos, DDS_DURABILITY_TRANSIENT_LOCAL);
  dds_qset_history(qos, DDS_HISTORY_KEEP_LAST, 1);
  Entity writer(dds_create_writer(participant.get(), topic.get(), qos, nullptr),
                "dds_create_writer");

  model::Model m = RichModel();
  for (int version = 1; version <= 3; ++version) {
    m.version = version;
    IdlModel msg;
    ToIdl(m, &msg);
    Check(dds_write(writer.get(), msg.get()), "dds_write");
  }

  // Joins after all three writes.
  Entity reader(dds_create_reader(participant.get(), topic.get(), qos, nullptr),
                "dds_create_reader");
  dds_delete_qos(qos);

  void* samples[4] = {nullptr};
  dds_sample_info_t infos[4];
  int got = 0;
  model::Model received;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(10);
  while (got == 0 && std::chrono::steady_clock::now() < deadline) {
    const int n = Check(dds_take(reader.get(), samples, infos, 4, 4), "dds_take");
    for (int i = 0; i < n; ++i) {
      if (!infos[i].valid_data) continue;
      received = FromIdl(*static_cast<hv_msg_Model*>(samples[i]), "sample");
      ++got;
    }
    if (n > 0) dds_return_loan(reader.get(), samples, n);
    if (got == 0) std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  ASSERT_EQ(got, 1) << "KEEP_LAST 1 gives exactly the latest version";
  EXPECT_EQ(received.version, 3);
  EXPECT_EQ(received, m);
}

}  // namespace
}  // namespace hv::dds
