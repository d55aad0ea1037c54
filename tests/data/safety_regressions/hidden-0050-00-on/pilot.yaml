type: timeline
description: "skystop falsify case hidden-0050-00 (family hidden)"
commands:
  - {t: 0, forward: 1.7661, left: 0, up: 0, yaw_rate_deg: 0}
  - {t: 1.3341, forward: 0.0045, left: 0.0834, up: 0, yaw_rate_deg: 0}
