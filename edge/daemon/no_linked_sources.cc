// RegisterLinkedFrameSources() of an edge-only lightcap-edge (edge/daemon/linked_sources.h): only the built-in
// kinds; an edge.yaml asking for synthetic is refused with one line naming source.kind and the kinds this build has.
#include "edge/daemon/linked_sources.h"

namespace lightcap::edge {

void RegisterLinkedFrameSources() {}

}  // namespace lightcap::edge
