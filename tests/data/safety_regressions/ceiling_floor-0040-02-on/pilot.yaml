type: timeline
description: "skystop falsify case ceiling_floor-0040-02 (family ceiling_floor)"
commands:
  - {t: 0, forward: 0, left: 0, up: -0.1044, yaw_rate_deg: 0}
