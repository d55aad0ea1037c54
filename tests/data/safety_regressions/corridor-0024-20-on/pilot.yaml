type: timeline
description: "skystop falsify case corridor-0024-20 (family corridor)"
commands:
  - {t: 0, forward: 0, left: 0, up: 0, yaw_rate_deg: 0}
  - {t: 1.4108, forward: 0, left: 0.2605, up: 0, yaw_rate_deg: 12.6001}
