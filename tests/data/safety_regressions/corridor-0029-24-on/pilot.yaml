type: timeline
description: "skystop falsify case corridor-0029-24 (family corridor)"
commands:
  - {t: 0, forward: 0.8065, left: 0, up: 0, yaw_rate_deg: -6.3493}
