// The reader contract (tests/fuzz/reader_contract.h) for the edge's edge.yaml reader.
#include "edge/config/edge_config.h"
#include "tests/fuzz/reader_contract.h"

namespace lightcap::fuzz {

Verdict CheckEdgeConfig(std::string_view bytes) {
  return RunReader("edge.yaml", [&] {
    const edge::EdgeConfig c = edge::ParseEdgeConfig(std::string(bytes), "edge.yaml", ScratchDir());
    for (const Verdict& v :
         {Finite(c.heartbeat_period_s, "heartbeat_period_s"), Finite(c.source.fps, "source.fps"),
          Finite(c.source.speed, "source.speed"), Finite(c.delivery.resend_buffer_seconds, "resend_buffer_seconds"),
          Finite(c.delivery.drain_timeout_s, "drain_timeout_s")})
      if (!v.empty()) return v;
    if (c.unit_id.empty()) return Verdict("an empty unit_id");
    return Verdict();
  });
}

}  // namespace lightcap::fuzz
