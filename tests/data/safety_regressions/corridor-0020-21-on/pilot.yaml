type: timeline
description: "skystop falsify case corridor-0020-21 (family corridor)"
commands:
  - {t: 0, forward: 0, left: 3.9039, up: 0, yaw_rate_deg: 0}
  - {t: 1.447, forward: 0, left: 0, up: 0, yaw_rate_deg: 0}
  - {t: 2.6071, forward: 0, left: 0.2494, up: 0, yaw_rate_deg: 0}
