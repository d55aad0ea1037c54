type: timeline
description: "skystop falsify case hidden-0050-22 (family hidden)"
commands:
  - {t: 0, forward: 0.6926, left: 0, up: 0, yaw_rate_deg: 0}
  - {t: 3.478, forward: 0, left: 0, up: 0, yaw_rate_deg: 0}
  - {t: 4.2746, forward: 0.0131, left: -0.0513, up: 0, yaw_rate_deg: 0}
