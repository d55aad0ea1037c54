type: timeline
description: "skystop falsify case ceiling_floor-0040-22 (family ceiling_floor)"
commands:
  - {t: 0, forward: 0, left: 0, up: 0.0633, yaw_rate_deg: 0}
