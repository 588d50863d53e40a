"""Everything that knows the wire: CDR packing, message <-> core types, QoS, the topic table,
and the autopilot set-points of a guidance/reference message. Nodes, recording, contracts,
applications and the study use it; the core never imports it."""
